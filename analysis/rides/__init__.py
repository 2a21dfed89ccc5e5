"""Rides: the wobble onset of a ride (paper Figure 9 analogue) and the hysteresis study.

* `onset`: band-passed envelope of the lateral acceleration, wobble episodes (`detect_wobble`),
  spectrogram;
* `ride`: a scenario simulated, measured by its IMU and analysed (`run_scenario`);
* `hysteresis`: onset and disappearance speed against the ramp acceleration (`hysteresis_study`),
  on the reduced model, the multibody or both (`HysteresisComparison`), with `wobble_cycle` (the
  wobble limit cycle as the reference of the relative criterion; `wobble_cycle_rides`: the
  multibody's own, from constant-speed rides on its cycle) and
  `hysteresis_fit` (the a -> 0 trend and the verdict);
* `plots`: the figures of both.
"""
from analysis.rides.hysteresis import (DEFAULT_ACCELERATIONS_M_S2, STUDY_KICKS, STUDY_THRESHOLD_G, HysteresisSetup,
                                       hysteresis_study, quasi_static_check)
from analysis.rides.hysteresis_result import HysteresisComparison, HysteresisResult, SweepRun
from analysis.rides.hysteresis_fit import SLOW_END_EXPONENT, VANISH_TOL_M_S, conclude, power_law_limit
from analysis.rides.onset import OnsetAnalysis, WobbleEpisode, band_envelope, detect_wobble, spectrogram
from analysis.rides.plots import plot_hysteresis, plot_hysteresis_comparison, plot_ride
from analysis.rides.ride import DEFAULT_SWEEP_BIKE, RideResult, default_sweep_scenario, run_scenario
from analysis.rides.wobble_cycle import WobbleCycleReference, wobble_cycle_reference

__all__ = ["DEFAULT_ACCELERATIONS_M_S2", "DEFAULT_SWEEP_BIKE", "HysteresisComparison", "HysteresisResult",
           "HysteresisSetup",
           "OnsetAnalysis", "RideResult", "SLOW_END_EXPONENT", "STUDY_KICKS", "STUDY_THRESHOLD_G", "SweepRun",
           "VANISH_TOL_M_S", "WobbleCycleReference", "WobbleEpisode", "band_envelope", "conclude",
           "default_sweep_scenario", "detect_wobble", "hysteresis_study", "plot_hysteresis",
           "plot_hysteresis_comparison", "plot_ride",
           "power_law_limit", "quasi_static_check", "run_scenario", "spectrogram", "wobble_cycle_reference"]
