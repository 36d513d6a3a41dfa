"""Planning before measuring: the paper's layouts, weight numbers, Table 1, the
Figure 2 sweep, layout optimisation and simulated parallaxes."""
