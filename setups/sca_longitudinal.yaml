# Longitudinal SCA of the thesis (Sec. 6.3, Table 6.1 as reconstructed in docs/autoland-setups.md):
# the pitch law q'_cmd = K_q (q_ref - q) + K_iq int(q_ref - q), q_ref from K_theta (theta_ref - theta)
# through the kinematics, with the incremental NDI of models/laws/sca.py, in level flight at 1000 ft,
# 70 m/s CAS. The inverse model's longitudinal parameters stay nominal (the thesis did not need them:
# longitudinal tolerances are 10 %). Signals and criteria in SI units and rad (deg in comments).
run: sca_longitudinal
description: longitudinal SCA (NDI pitch law) of the RCAM, thesis Table 6.1
modules: [setups.sca_lateral]
tunables:
  sca_K_theta: {start: 1.0, lower: 0.2, upper: 5.0, unit: 1/s, description: "pitch attitude gain (Sec. 6.3)"}
  sca_K_q: {start: 2.5, lower: 0.5, upper: 10.0, unit: 1/s, description: "pitch-rate gain (Sec. 6.3)"}
  sca_Kiq: {start: 0.5, lower: 0.0, upper: 5.0, unit: 1/s^2, description: "pitch-rate integral gain (eq. 5.30)"}
cases:
  nominal: {params: {mass: 120000.0}}
  # the loading corners of rcam.md sec. 6; the published model inverts x_cg (models/rcam/airframe.py):
  # x_cg 0.15 is its least stable, 0.31 its most nose-heavy case
  heavy_least_stable: {params: {mass: 150000.0, x_cg: 0.15}}
  light_nose_heavy: {params: {mass: 100000.0, x_cg: 0.31}}
analyses:
  lin: {function: "setups.sca_lateral:linear"}
  pitch: {function: "setups.sca_lateral:simulation", args: {sim: pitch}}
  turbulence: {function: "setups.sca_lateral:simulation", args: {sim: turbulence}}
setups:
  pitch:
    description: "longitudinal SCA, thesis Table 6.1 (reconstructed)"
    tunables: [sca_K_theta, sca_K_q, sca_Kiq]
    criteria:
      # thesis: THrt <= 2.5 s as an inequality
      THrt: {analysis: pitch, function: "criteria.time:rise_time", args: {signal: theta}, unit: "s",
             good_high: 1.5, bad_high: 2.5, role: inequality, description: "rise time of theta, 2 deg step"}
      # thesis: THos < 5 % as an inequality
      THos: {analysis: pitch, function: "criteria.time:overshoot", args: {signal: theta}, unit: "%",
             good_high: 2.0, bad_high: 5.0, role: inequality, description: "overshoot of theta"}
      # tailplane activity: 5 deg/s good, 10 deg/s bad for a 2 deg step, clear of the 15 deg/s rate limit
      DEdot: {analysis: pitch, function: "criteria.time:max_rate_after", args: {signal: dT_c, after: 1.2},
              unit: "rad/s", good_high: 0.0872665, bad_high: 0.174533,
              description: "max tailplane command rate after t_s + 0.2 s"}
      # control effort of the step: 2 deg good, 4 deg bad of tailplane for 2 deg of pitch (assumption)
      THcontr: {analysis: pitch, function: "criteria.time:max_deviation", args: {signal: dT, about: start},
                unit: "rad", good_high: 0.0349066, bad_high: 0.0698132,
                description: "largest tailplane deflection from trim in the pitch step"}
      # passive, as in the thesis: pitch attitude held in light turbulence
      THturb: {analysis: turbulence, function: "criteria.time:max_deviation", args: {signal: theta},
               unit: "rad", role: passive, description: "max |theta - mean| in 30 s of light turbulence"}
      # 0.1 g good, 0.2 g bad: ride quality in light turbulence (assumption)
      NZturb: {analysis: turbulence, function: "criteria.time:max_deviation", args: {signal: nz}, unit: "-",
               good_high: 0.1, bad_high: 0.2, description: "max |nz - mean| in 30 s of light turbulence"}
      # as the lateral damp: 0.5 good, 0.4 bad
      DAMP: {analysis: lin, function: "criteria.linear:min_damping", unit: "-", good_low: 0.5, bad_low: 0.4,
             args: {states: [u, w, q, theta, dT, int_q, alpha_filter, int_Vcas]},
             description: "minimum damping of the longitudinal closed-loop modes"}
      # the inner (pitch-rate) loop damped more than the whole: 0.6 good, 0.5 bad (assumption)
      DAMPdi: {analysis: lin, function: "criteria.linear:min_damping", unit: "-", good_low: 0.6, bad_low: 0.5,
               args: {states: [q, dT, int_q]}, description: "minimum damping of the pitch-rate loop's modes"}
      # margins: 6 dB / 4 dB and 60 deg / 45 deg as the lateral set-up (pmAD good-low 60 deg)
      gmAD: {analysis: lin, function: "criteria.linear:gain_margin_db", args: {break_at: dT_c}, unit: "dB",
             good_low: 6.0, bad_low: 4.0, description: "gain margin at the tailplane actuator command"}
      pmAD: {analysis: lin, function: "criteria.linear:phase_margin_deg", args: {break_at: dT_c}, unit: "deg",
             good_low: 60.0, bad_low: 45.0, description: "phase margin at the tailplane actuator command"}
      gmSQ: {analysis: lin, function: "criteria.linear:gain_margin_db", args: {break_at: q}, unit: "dB",
             good_low: 6.0, bad_low: 4.0, description: "gain margin at the pitch-rate sensor"}
      pmSQ: {analysis: lin, function: "criteria.linear:phase_margin_deg", args: {break_at: q}, unit: "deg",
             good_low: 60.0, bad_low: 45.0, description: "phase margin at the pitch-rate sensor"}
      gmSG: {analysis: lin, function: "criteria.linear:gain_margin_db", args: {break_at: theta}, unit: "dB",
             good_low: 6.0, bad_low: 4.0, description: "gain margin at the pitch attitude sensor"}
      pmSG: {analysis: lin, function: "criteria.linear:phase_margin_deg", args: {break_at: theta}, unit: "deg",
             good_low: 60.0, bad_low: 45.0, description: "phase margin at the pitch attitude sensor"}
steps:
  - {name: pitch_law, setups: [pitch], solver: {method: pattern, max_evals: 300}}
