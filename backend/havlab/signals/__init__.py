"""havlab.signals: vibration analysis over numpy/scipy (ISO 5349-1, ISO 8041-1, IEC 61260-1, ISO 10819).

Pure functions (arrays in, arrays out, time on the last axis, `fs` in Hz) plus small streaming accumulators for
recordings that do not fit in memory. Modules: weighting (Wh), metrics (RMS, peak, crest, a_hv, MTVV), exposure
(A(8), EAV/ELV, HSE points), spectra (FFT, PSD, third-octave, spectrogram), transmissibility (reduction %, T(f),
TR_M/TR_H, H1), analysis (one pass over a recording) and comparison (against a baseline), shared by the CLI
and the service.
"""

from havlab.signals.analysis import (
    ChannelAnalysis,
    RecordingAnalysis,
    analyse_chunks,
    analyse_recording,
    analysis_to_dict,
    iter_chunks,
)
from havlab.signals.comparison import Comparison, ComparisonRow, compare_analyses, comparison_to_dict
from havlab.signals.exposure import (
    EAV_M_PER_S2,
    ELV_M_PER_S2,
    REFERENCE_DURATION_S,
    ExposureAssessment,
    assess_exposure,
    combined_daily_exposure,
    daily_exposure,
    exposure_points,
    time_to_reach,
)
from havlab.signals.metrics import (
    SignalStats,
    crest_factor,
    mtvv,
    peak,
    rms,
    running_rms,
    time_window,
    vector_sum,
)
from havlab.signals.spectra import (
    Spectrogram,
    Spectrum,
    ThirdOctaveBands,
    WelchAccumulator,
    amplitude_spectrum,
    band_power,
    default_nperseg,
    psd,
    spectrogram,
    third_octave_bands,
    third_octave_rms,
)
from havlab.signals.transmissibility import (
    FrequencyResponse,
    TransmissibilityMeans,
    band_means,
    band_transmissibility,
    frequency_response_h1,
    reduction_percent,
    transmissibility_spectrum,
)
from havlab.signals.weighting import WeightingError, WhFilter, wh_filter, wh_response, wh_sos

__all__ = [
    "EAV_M_PER_S2",
    "ELV_M_PER_S2",
    "REFERENCE_DURATION_S",
    "ChannelAnalysis",
    "Comparison",
    "ComparisonRow",
    "ExposureAssessment",
    "FrequencyResponse",
    "RecordingAnalysis",
    "SignalStats",
    "Spectrogram",
    "Spectrum",
    "ThirdOctaveBands",
    "TransmissibilityMeans",
    "WeightingError",
    "WelchAccumulator",
    "WhFilter",
    "amplitude_spectrum",
    "analyse_chunks",
    "analyse_recording",
    "analysis_to_dict",
    "assess_exposure",
    "band_means",
    "band_power",
    "band_transmissibility",
    "combined_daily_exposure",
    "compare_analyses",
    "comparison_to_dict",
    "crest_factor",
    "daily_exposure",
    "default_nperseg",
    "exposure_points",
    "frequency_response_h1",
    "iter_chunks",
    "mtvv",
    "peak",
    "psd",
    "reduction_percent",
    "rms",
    "running_rms",
    "spectrogram",
    "third_octave_bands",
    "third_octave_rms",
    "time_to_reach",
    "time_window",
    "transmissibility_spectrum",
    "vector_sum",
    "wh_filter",
    "wh_response",
    "wh_sos",
]
