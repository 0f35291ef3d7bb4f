"""The search (paper §4.1-4.3, eq. 21-23, Table 2): the index grid mu x sigma x K, its
deterministic memoised evaluator, the criteria (Eudis, sf, ln K * BIC, IBE, ibe-z), the
15 % budget and the optimisers (exhaustive, random, SA, SA + mutation, SA-RL, polish).

The public names are exported by :mod:`lfd_sim.learning`.
"""
