"""JSBSim aircraft definitions imported as CasADi symbolic models (docs/models/jsbsim.md)."""
