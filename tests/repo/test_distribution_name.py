"""The distribution is `bicycle-shimmy` (the name `shimmy` on PyPI belongs to an unrelated project);
the command stays `shimmy`, the import packages stay tyres, bikes, scenarios and analysis."""
import configparser
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_distribution_command_and_packages():
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    assert cfg["metadata"]["name"] == "bicycle-shimmy"
    assert cfg["options.entry_points"]["console_scripts"].split() == ["shimmy", "=", "analysis.cli:main"]
    assert cfg["options.packages.find"]["include"].split() == ["bikes", "bikes.*", "tyres", "tyres.*", "scenarios",
                                                               "scenarios.*", "analysis", "analysis.*"]
    readme = (ROOT / "README.md").read_text()
    assert "pip install bicycle-shimmy" in readme and "python -m analysis.cli" in readme
