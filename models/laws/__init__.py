"""Control laws written as CasADi expressions of the flight control computer's measurements."""
