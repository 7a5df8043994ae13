"""Reference models used only to validate the lumped model and to compare speed.

`fullfe`: nonlinear FE (OpenSees) of the whole suspension, the "truth"; `flexbody`: linear
Craig-Bampton flexible-body beam in Exudyn (the ADAMS/Flex analogue); `study`: the three models
side by side (paper section 3.3, Figures 12-13).
"""
