"""What the size-distribution family provides: descriptions only, so listing imports no model."""

from __future__ import annotations

from solderpaste.core.hookspecs import Provides

_P = "solderpaste.distributions.parametric:"
_C = "solderpaste.distributions.composite:"

PROVIDES = [
    Provides("distribution", "equal", _P + "EqualDistribution",
             "Equal (monodisperse) spheres of one radius"),
    Provides("distribution", "normal", _P + "NormalDistribution",
             "Normal radii (5.8) truncated at r > 0, as the thesis redraws negatives"),
    Provides("distribution", "lognormal", _P + "LognormalDistribution",
             "Log-normal radii, density (5.12), by mean/std of r or of ln r"),
    Provides("distribution", "bimodal", _C + "BimodalDistribution",
             "Two sizes by size ratio and number fraction (Appendix 1, flag 4)"),
    Provides("distribution", "mixture", _C + "MixtureDistribution",
             "Weighted or counted components of any kind (e.g. thesis 6.1.3, Figure 6.10)"),
    Provides("distribution", "empirical", "solderpaste.distributions.empirical:"
             "EmpiricalDistribution",
             "A measured cumulative curve (Figure 5.9): sieve, laser diffraction or count"),
    Provides("study", "size-distribution",
             "solderpaste.studies.distributions:SizeDistributionStudy",
             "pdf, cdf, quantiles, moments, powder type and a sampled histogram (Figs 5.10, 5.11)"),
    Provides("study", "distribution-work-precision",
             "solderpaste.studies.distributions:DistributionWorkPrecision",
             "error against run time of moments, quantiles and sampling, against mpmath"),
]
