"""The progress bar of a simulation: simulated seconds on stderr (tqdm), off unless asked for."""
from __future__ import annotations

from tqdm import tqdm

BAR_FORMAT = "{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} s simulated [{elapsed}<{remaining}]"


def simulated_time_bar(duration_s: float, desc: str, enabled: bool) -> tqdm:
    """A tqdm bar over `duration_s` of simulated time (update it by simulated seconds)."""
    return tqdm(total=duration_s, desc=desc, bar_format=BAR_FORMAT, disable=not enabled, leave=False)
