"""ga: the paper's genetic algorithm (section 4), batched over many problems, and its IPOPT polish."""
