"""Scenarios: compositions of aircraft, environment, sensors, flight control computer, law and a scenario definition."""
