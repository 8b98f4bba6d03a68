# Lateral SCA of the thesis (Ch. 5, Table 5.1): incremental NDI attitude control of the RCAM
# in symmetric level flight at 1000 ft, 70 m/s CAS, 120 t. Tunables are the law's parameter names
# (models/laws/sca.py): 6 gains, the bank command model's frequency and the 8 inverse-model tolerances
# p*_u (bounded by the model's 30 %).
# Steps reproduce the thesis's study: controller 1 (gains, nominal case), controller 2 (gains, 4 cases),
# controller 3 (gains and p*_u, 4 cases). Signals and criteria in SI units and rad (deg in comments).
run: sca_lateral
description: lateral SCA (NDI) of the RCAM, thesis Table 5.1
modules: [setups.sca_lateral, setups.sca_figures]
tunables:
  # gains of eq. 5.27 and 5.30; bounds: a bandwidth range the RCAM's surfaces and the 0.15 s actuators allow
  sca_K_phi: {start: 0.9, lower: 0.3, upper: 3.0, unit: 1/s, description: "bank gain of KE"}
  sca_K_psi: {start: 0.3, lower: 0.05, upper: 1.5, unit: 1/s, description: "heading gain of KE"}
  sca_Kpp: {start: 1.5, lower: 0.5, upper: 6.0, unit: 1/s, description: "roll-rate proportional gain"}
  sca_Kip: {start: 0.3, lower: 0.0, upper: 3.0, unit: 1/s^2, description: "roll-rate integral gain"}
  sca_Kpr: {start: 1.5, lower: 0.5, upper: 6.0, unit: 1/s, description: "yaw-rate proportional gain"}
  sca_Kir: {start: 0.3, lower: 0.0, upper: 3.0, unit: 1/s^2, description: "yaw-rate integral gain"}
  # the bank command model (thesis Sec. 5.1 / Fig. 5.2; damping 0.8 in models/laws/sca.py), a 15th tunable
  # beyond the thesis's 14: without it the bank response's speed is K_phi's, and the rise-time demand
  # then puts the attitude and PI zeros near the crossover (pmada 39 deg in the worst cases; README.md,
  # "The SCA runs"); bounds: model rise times of about 5 s down to 1.3 s
  sca_w_phi: {start: 1.1, lower: 0.5, upper: 2.0, unit: rad/s, description: "bank command model frequency"}
  # inverse-model parameters p*_u (thesis Sec. 5.4), within the model tolerances of 30 %
  ndi_tol_CY_beta: {start: 1.0, lower: 0.7, upper: 1.3, unit: "-", description: "inverse model's CY_beta factor"}
  ndi_tol_Cl_beta: {start: 1.0, lower: 0.7, upper: 1.3, unit: "-", description: "inverse model's Cl_beta factor"}
  ndi_tol_Cn_beta: {start: 1.0, lower: 0.7, upper: 1.3, unit: "-", description: "inverse model's Cn_beta factor"}
  ndi_tol_Cl_p: {start: 1.0, lower: 0.7, upper: 1.3, unit: "-", description: "inverse model's Cl_p factor"}
  ndi_tol_Cl_r: {start: 1.0, lower: 0.7, upper: 1.3, unit: "-", description: "inverse model's Cl_r factor"}
  ndi_tol_Cn_p: {start: 1.0, lower: 0.7, upper: 1.3, unit: "-", description: "inverse model's Cn_p factor"}
  ndi_tol_Cn_r: {start: 1.0, lower: 0.7, upper: 1.3, unit: "-", description: "inverse model's Cn_r factor"}
  ndi_tol_Cn_dR: {start: 1.0, lower: 0.7, upper: 1.3, unit: "-", description: "inverse model's Cn_dR factor"}
cases:
  # nominal loading: 120 t, x_cg 0.23, z_cg 0.10 (rcam.md sec. 1), all tolerances 1
  nominal: {params: {mass: 120000.0}}
  # worst cases as the thesis found them (Sec. 5.4): for controller 1, the 14 lateral tolerances ranked by
  # how far one at a bound raises the worst scaled linear criterion; the corners of the 9 most influential
  # (Cl_p, Ixx, Cn_p, Cl_dA, Cn_dR, CY_beta, Cl_beta, Cn_r, Cl_dR; the others nominal) gridded, 512 corners;
  # the 3 worst kept (all by damping: 0.30, 0.32, 0.33). Found with controller 1 of the law before the bank
  # command model (sca_w_phi 0; K_phi 0.45, K_psi 0.40, Kpp 1.84, Kip 0.63, Kpr 1.04, Kir 0): reproduce
  # with setups.sca_lateral.worst_corners(those tunables, base={mass: 120000}).
  worst1: {params: {mass: 120000.0, tol_Cl_p: 0.7, tol_Ixx: 1.1, tol_Cn_p: 1.3, tol_Cl_dA: 0.7, tol_Cn_dR: 0.7,
                    tol_CY_beta: 0.7, tol_Cl_beta: 1.3, tol_Cn_r: 0.7, tol_Cl_dR: 1.3}}
  worst2: {params: {mass: 120000.0, tol_Cl_p: 0.7, tol_Ixx: 1.1, tol_Cn_p: 1.3, tol_Cl_dA: 0.7, tol_Cn_dR: 0.7,
                    tol_CY_beta: 0.7, tol_Cl_beta: 1.3, tol_Cn_r: 0.7, tol_Cl_dR: 0.7}}
  worst3: {params: {mass: 120000.0, tol_Cl_p: 0.7, tol_Ixx: 1.1, tol_Cn_p: 1.3, tol_Cl_dA: 0.7, tol_Cn_dR: 0.7,
                    tol_CY_beta: 0.7, tol_Cl_beta: 1.3, tol_Cn_r: 1.3, tol_Cl_dR: 1.3}}
# the 14 lateral tolerances of thesis eq. 5.16 (setups.sca_lateral.LATERAL_TOLERANCES) with the ranges of the
# RCAM's parameter table (models/rcam/aircraft.py: 30 % on the coefficients and Ixz, 10 % on Ixx and Izz):
# the box of `mops worst` and `mops robust` (docs/robustness.md)
uncertain:
  tol_CY_beta: [0.7, 1.3]
  tol_CY_dR: [0.7, 1.3]
  tol_Cl_beta: [0.7, 1.3]
  tol_Cl_p: [0.7, 1.3]
  tol_Cl_r: [0.7, 1.3]
  tol_Cl_dA: [0.7, 1.3]
  tol_Cl_dR: [0.7, 1.3]
  tol_Cn_beta: [0.7, 1.3]
  tol_Cn_p: [0.7, 1.3]
  tol_Cn_r: [0.7, 1.3]
  tol_Cn_dR: [0.7, 1.3]
  tol_Ixx: [0.9, 1.1]
  tol_Izz: [0.9, 1.1]
  tol_Ixz: [0.7, 1.3]
analyses:
  lin: {function: "setups.sca_lateral:linear"}
  roll: {function: "setups.sca_lateral:simulation", args: {sim: roll}}
  heading: {function: "setups.sca_lateral:simulation", args: {sim: heading}}
  crosswind: {function: "setups.sca_lateral:simulation", args: {sim: crosswind}}
setups:
  sca:
    description: "lateral SCA, the 22 criteria of thesis Table 5.1"
    tunables: [sca_K_phi, sca_K_psi, sca_Kpp, sca_Kip, sca_Kpr, sca_Kir, sca_w_phi]
    criteria:
      # 6 dB good, 4 dB bad: the thesis's scaling example (Sec. 6.4)
      gmada: {analysis: lin, function: "criteria.linear:gain_margin_db", args: {break_at: dA_c}, unit: "dB",
               good_low: 6.0, bad_low: 4.0, description: "gain margin at the aileron actuator command"}
      # 60 deg good (thesis Table 6.4, pmAD), 45 deg bad (assumption)
      pmada: {analysis: lin, function: "criteria.linear:phase_margin_deg", args: {break_at: dA_c}, unit: "deg",
               good_low: 60.0, bad_low: 45.0, description: "phase margin at the aileron actuator command"}
      # 6 dB good, 4 dB bad: the thesis's scaling example (Sec. 6.4)
      gmadr: {analysis: lin, function: "criteria.linear:gain_margin_db", args: {break_at: dR_c}, unit: "dB",
               good_low: 6.0, bad_low: 4.0, description: "gain margin at the rudder actuator command"}
      # 60 deg good (thesis Table 6.4, pmAD), 45 deg bad (assumption)
      pmadr: {analysis: lin, function: "criteria.linear:phase_margin_deg", args: {break_at: dR_c}, unit: "deg",
               good_low: 60.0, bad_low: 45.0, description: "phase margin at the rudder actuator command"}
      # 6 dB good, 4 dB bad: the thesis's scaling example (Sec. 6.4)
      gmasp: {analysis: lin, function: "criteria.linear:gain_margin_db", args: {break_at: p}, unit: "dB",
               good_low: 6.0, bad_low: 4.0, description: "gain margin at the roll-rate sensor"}
      # 60 deg good (thesis Table 6.4, pmAD), 45 deg bad (assumption)
      pmasp: {analysis: lin, function: "criteria.linear:phase_margin_deg", args: {break_at: p}, unit: "deg",
               good_low: 60.0, bad_low: 45.0, description: "phase margin at the roll-rate sensor"}
      # 6 dB good, 4 dB bad: the thesis's scaling example (Sec. 6.4)
      gmasr: {analysis: lin, function: "criteria.linear:gain_margin_db", args: {break_at: r}, unit: "dB",
               good_low: 6.0, bad_low: 4.0, description: "gain margin at the yaw-rate sensor"}
      # 60 deg good (thesis Table 6.4, pmAD), 45 deg bad (assumption)
      pmasr: {analysis: lin, function: "criteria.linear:phase_margin_deg", args: {break_at: r}, unit: "deg",
               good_low: 60.0, bad_low: 45.0, description: "phase margin at the yaw-rate sensor"}
      # 0.5 good, 0.4 bad (assumption; a damping of 0.25 then scales to 2.5)
      damp: {analysis: lin, function: "criteria.linear:min_damping", args: {states: [v, p, r, phi, psi, dA, dR, int_p, int_r, beta_hat, beta_int]}, unit: "-",
               good_low: 0.5, bad_low: 0.4, description: "minimum damping of the lateral closed-loop modes"}
      # thesis: 2.5 s demanded as an inequality (c^ <= 1 at 2.5 s)
      phrt: {analysis: roll, function: "criteria.time:rise_time", args: {signal: phi}, unit: "s",
               good_high: 1.5, bad_high: 2.5, role: inequality, description: "rise time of phi (10 to 90 %)"}
      # bank overshoot above 5 % is noticed by pilots; 15 % is a lightly damped roll (HQ practice, assumption)
      phos: {analysis: roll, function: "criteria.time:overshoot", args: {signal: phi}, unit: "%",
               good_high: 5.0, bad_high: 15.0, description: "overshoot of phi"}
      # 0.2 deg good, 0.5 deg bad: a held bank within the resolution a pilot reads (assumption)
      phst: {analysis: roll, function: "criteria.time:max_error_after", args: {signal: phi, after: 15.0, target: phi_ref}, unit: "rad",
               good_high: 0.00349066, bad_high: 0.00872665, description: "max |phi - phi_ref| after 15 s"}
      # the turn rate follows the bank: within 0.5 s of the bank's rise-time demand (assumption)
      psdd: {analysis: roll, function: "criteria.time:rise_time", args: {signal: psi_dot}, unit: "s",
               good_high: 2.0, bad_high: 3.0, description: "rise time of the turn rate"}
      # 0.05 deg/s good, 0.1 deg/s bad: a coordinated turn's rate (about 1.4 deg/s) within 4 to 7 % (assumption)
      phds: {analysis: roll, function: "criteria.time:max_error_after", args: {signal: psi_dot, after: 15.0, target: psi_dot_ref}, unit: "rad/s",
               good_high: 0.000872665, bad_high: 0.00174533, description: "max |psi' - g tan(phi_ref)/Vtas| after 15 s"}
      # the rate of the aileron command, not of the surface: the RCAM's 25 deg/s aileron is rate-limited
      # beyond t_s + 0.2 s by the initial jump of any design meeting phrt, so its rate would be a constant;
      # averaged over 0.1 s (5 FCC frames; assumption): between two frames, one quantisation step of the
      # command (0.0067 rad from the quantised sensors) read 0.333 rad/s, the response's own rate being
      # lower; over 0.1 s such a step reads 0.067 rad/s, below the good value, while the response keeps its rate.
      # 10 deg/s good, 20 deg/s bad: activity clear of the 25 deg/s rate limit (docs/models/rcam.md sec. 6)
      dda: {analysis: roll, function: "criteria.time:max_rate_after", args: {signal: dA_c, after: 1.2, span: 0.1},
               unit: "rad/s", good_high: 0.174533, bad_high: 0.349066,
               description: "max aileron command rate (mean over 0.1 s) after t_s + 0.2 s"}
      # heading capture of a small step within 4 to 6 s, typical of transport autopilots (assumption)
      psrt: {analysis: heading, function: "criteria.time:rise_time", args: {signal: psi}, unit: "s",
               good_high: 4.0, bad_high: 6.0, description: "rise time of psi"}
      # as phos
      psos: {analysis: heading, function: "criteria.time:overshoot", args: {signal: psi}, unit: "%",
               good_high: 5.0, bad_high: 15.0, description: "overshoot of psi"}
      # 0.1 deg good, 0.25 deg bad: 2 to 5 % of the 5 deg step (assumption)
      psst: {analysis: heading, function: "criteria.time:max_error_after", args: {signal: psi, after: 15.0, target: psi_ref}, unit: "rad",
               good_high: 0.00174533, bad_high: 0.00436332, description: "max |psi - psi_ref| after 15 s"}
      # 0.1 deg good, 0.3 deg bad: the heading step by rudder leaves the wings level (assumption)
      pher: {analysis: heading, function: "criteria.time:mean_abs_error", args: {signal: phi, after: 0.0, before: 15.0}, unit: "rad",
               good_high: 0.00174533, bad_high: 0.00523599, description: "integral of |phi| over 15 s / 15 s (decoupling)"}
      # as dda (the command's rate over 0.1 s): clear of the 25 deg/s rudder rate limit
      ddr: {analysis: heading, function: "criteria.time:max_rate_after", args: {signal: dR_c, after: 1.2, span: 0.1},
               unit: "rad/s", good_high: 0.174533, bad_high: 0.349066,
               description: "max rudder command rate (mean over 0.1 s) after t_s + 0.2 s"}
      # 2 deg good, 4 deg bad: the 6 m/s step (not the thesis's 16 m/s: the RCAM's aileron cannot hold
      # its sideslip, see setups/sca_lateral.py SIMULATIONS) is 4.8 deg of sideslip; a bank upset below
      # 4 deg needs no pilot action (assumption)
      phwe: {analysis: crosswind, function: "criteria.time:peak_abs", args: {signal: phi}, unit: "rad",
               good_high: 0.0349066, bad_high: 0.0698132, description: "max |phi| after the 6 m/s crosswind step"}
      # 10 deg good, 20 deg bad: keep a third of the 30 deg rudder travel (rcam.md sec. 4) in reserve
      drpeak: {analysis: crosswind, function: "criteria.time:peak_abs", args: {signal: dR, before: 5.0}, unit: "rad",
               good_high: 0.174533, bad_high: 0.349066, description: "peak |dR| in the first 5 s of the crosswind step"}
  sca_inverse:
    description: "the inverse model's parameters p*_u, tuned with the SCA's criteria (controller 3)"
    tunables: [ndi_tol_CY_beta, ndi_tol_Cl_beta, ndi_tol_Cn_beta, ndi_tol_Cl_p, ndi_tol_Cl_r, ndi_tol_Cn_p,
               ndi_tol_Cn_r, ndi_tol_Cn_dR]
    criteria: {}
steps:
  # pattern search throughout: the rate-limited responses make the time criteria kinked, and SLSQP with
  # finite differences stalled at min-max 1.5 on step 1 where pattern search reached 0.55
  - {name: controller1, setups: [sca], cases: [nominal], solver: {method: pattern, max_evals: 400}}
  - {name: controller2, setups: [sca], solver: {method: pattern, max_evals: 400}}
  - {name: controller3, setups: [sca, sca_inverse], solver: {method: pattern, max_evals: 800}}
report:
  figures: [sca_parallel, sca_simulations, sca_loops, sca_poles, sca_fresh_damping]
