"""What the packing family provides: descriptions only, so listing imports no model."""

from __future__ import annotations

from solderpaste.core.hookspecs import Provides

_S = "solderpaste.studies.packing:"

PROVIDES = [
    Provides("relaxation", "relocation", "solderpaste.packing.relocation:RelocationAlgorithm",
             "The thesis' relaxation: relocation, disturbance, random order, expansion and "
             "'grow' (5.19-5.21, Appendix 1)"),
    Provides("study", "packing", _S + "PackingStudy",
             "One random packing: positions, density, contacts, histograms and history "
             "(Figure 5.17, Table 5.1, Figures 5.20, 5.21)"),
    Provides("study", "packing-sweep", _S + "PackingSweep",
             "Packing density and contact number over powders, particle numbers and seeds "
             "(Figures 5.16, 5.18, 5.19)"),
    Provides("study", "packing-convergence", _S + "PackingConvergence",
             "Density and contact number against the overlap tolerance and N, with wall time"),
    Provides("study", "gamba-estimate", "solderpaste.studies.gamba:GambaEstimate",
             "Gamba's analytical packing densities (5.2)-(5.4) by cubature, with error "
             "against run time"),
]
