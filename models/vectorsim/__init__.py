"""The vectorised landing simulator: C generated from a frame's SX instruction list with the sample index in
the vector lanes (:mod:`~models.vectorsim.codegen`, :mod:`~models.vectorsim.driver`), built with the machine's
gcc per instruction set (:mod:`~models.vectorsim.build`) and run over a batch in blocks
(:mod:`~models.vectorsim.simulator`). :class:`models.simulation.Simulator` uses it by default."""
