"""baselines: CasADi/IPOPT direct collocation and TOPP-RA retiming on r2opt's dynamics."""
