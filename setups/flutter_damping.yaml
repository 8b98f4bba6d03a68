# Robust flutter damping augmentation of a wing section (docs/models/flutter.md; Carl & Gojny).
# A static state feedback on the four wing states, added to the aileron command, is tuned by
# min-max over a family of airspeeds (step 1, nominal mass) and then airspeeds x fuel mass (step 2)
# so that every closed-loop pole lies in the region Gamma: damping >= 0.10, real part <= -1.13 rad/s,
# oscillatory (aeroelastic) poles within 22 rad/s.
run: flutter_damping
description: static state feedback h, theta, h', theta' -> aileron; 12 Hz robust actuator loop
modules: [setups.flutter, setups.flutter_figures]
tunables:
  # Bounds: wide enough for the robust designs found (|k_theta| about 14), narrow enough to keep the
  # plunge/torsion static divergence the aileron can cause (k_h < -0.3 rad/m at 330 m/s) mostly out.
  k_h:        {start: 0.0, lower: -1.0,  upper: 1.0,  unit: rad/m,     description: "gain on plunge h (down)"}
  k_theta:    {start: 0.0, lower: -20.0, upper: 20.0, unit: rad/rad,   description: "gain on pitch theta (nose up)"}
  k_hdot:     {start: 0.0, lower: -0.05, upper: 0.05, unit: rad s/m,   description: "gain on plunge rate"}
  k_thetadot: {start: 0.0, lower: -3.0,  upper: 3.0,  unit: rad s/rad, description: "gain on pitch rate"}
cases:
  speeds: {grid: {eas: {linspace: [200.0, 330.0, 10]}, mass_factor: [1.0]}}            # U_D = 250 m/s
  fuel:   {grid: {eas: {linspace: [200.0, 330.0, 10]}, mass_factor: [0.85, 1.15]}}     # fuel mass -15 %/+15 %
analyses:
  loop: {function: "setups.flutter:closed_loop", args: {actuator: robust_12hz}}
  gust: {function: "setups.flutter:alpha0_step", args: {actuator: robust_12hz, amplitude_deg: 1.0}}
setups:
  flutter:
    tunables: [k_h, k_theta, k_hdot, k_thetadot]
    criteria:
      DAMP:   {analysis: loop, function: "criteria.linear:min_damping", unit: "-",
               good_low: 0.15, bad_low: 0.10,
               description: "minimum damping ratio over all seven closed-loop poles"}
      SIGMA:  {analysis: loop, function: "criteria.linear:max_real_part", unit: rad/s,
               good_high: -1.5, bad_high: -1.13,
               description: "largest real part over all seven poles (2 pi 0.18 Hz line)"}
      OMEGA:  {analysis: loop, function: "criteria.linear:max_modulus", args: {max_damping: 0.5}, unit: rad/s,
               good_high: 18.0, bad_high: 22.0,
               description: "largest modulus of the poles below damping 0.5 (smooth step 0.45 .. 0.55), 2 pi 3.5 Hz circle"}
      # 1 deg alpha0 step at the case's airspeed: peak aileron rate [rad/s]. Step 2 level: c^ <= 1, i.e.
      # DZmax <= 1.75 rad/s (100 deg/s). Why: an exploratory global search (scipy differential
      # evolution within the tunable bounds, 30 cases; not part of this run) found no gains meeting
      # Gamma with a small margin (DAMP >= 0.105, SIGMA <= -1.15 rad/s) with DZmax below 1.39 rad/s at
      # 330 m/s, so a typical actuator rate limit (40 to 60 deg/s,
      # assumption) is out of reach for a sharp 1 deg step; the inequality keeps the rate within 25 %
      # of that least need, so the optimiser cannot buy damping margin with ever more rate.
      DZmax:  {analysis: gust, function: "criteria.time:peak_abs", args: {signal: zeta_dot}, unit: rad/s,
               good_high: 1.4, bad_high: 1.75, role: passive,
               description: "peak aileron rate after a 1 deg alpha0 step"}
      H2bend: {analysis: loop, function: "criteria.linear:h2_norm", args: {inputs: alpha0, outputs: h},
               unit: m/(rad s^0.5), role: passive, cases: [speeds],
               description: "H2 norm alpha0 -> plunge h (bending response to alpha0 white noise)"}
# step 1: four starts (x0 and three Sobol points): the gradient method stops at the cliffs of OMEGA (mops.solvers.sqp)
steps:
  - {name: nominal_mass, setups: [flutter], cases: [speeds], solver: {method: sqp, max_evals: 300, options: {starts: 4}}}
  - {name: fuel_mass, setups: [flutter], cases: [speeds, fuel], roles: {"flutter.DZmax": inequality},
     solver: {method: pattern, max_evals: 500}}
report:
  figures: [flutter_root_locus, flutter_poles, flutter_gain_plane, flutter_step, flutter_actuators,
            flutter_comparison]
