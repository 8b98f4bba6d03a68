"""Linear fractional models of uncertain linearisations: LFT arithmetic (:mod:`models.lft.arithmetic`), the
LFT of a CasADi expression (:mod:`models.lft.graph`) and the uncertain closed loop of a scenario
(:mod:`models.lft.scenario`)."""
