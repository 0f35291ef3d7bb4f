"""The paper's claims: each stated once as data with its verdict rule (``paper``), the
paired statistics the rules read (``pairs``), and the claims whose rows and sections are
their own (``scale``: units and noise, claims 7-8; ``execution``: sharp turns, claim 9,
and the dynamics table). Claims 1-6 are applied beside their tables
(:mod:`lfd_sim.report.tables`), claim 10 beside the difficulty tables
(:mod:`lfd_sim.report.difficulty`)."""
