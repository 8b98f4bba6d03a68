# Speed and path tracking by TECS (thesis Sec. 6.3, Fig. 6.4; Table 6.3 as reconstructed in
# docs/autoland-setups.md "Set-up SPT/TECS"), on the approach at x = -3500 m on the RCAM's 3 deg path with
# the SCA inner loops held at the SCA runs' results (hold: setups/results/sca_lateral.result.json and
# setups/results/sca_longitudinal.result.json). Sim 1: flight-path angle step of 1 deg; sim 2: speed step of 5 m/s (glide slope
# mode off, calm air; both measured against the same approach flown without the step, which is no
# equilibrium: setups/autoland_landing.py); sim 3: the glide slope approach in turbulence and sensor noise. The margins
# gmSV/pmSV, gmAD/pmAD and DAMP of Table 6.3 come from the approach linearised on the glide path
# (setups/autoland_linear.py). Start values: the law defaults of models/laws/tecs.py (K_TI = K_EI = 1 started
# from an unstable energy loop, 0.6 rad/s). Good/bad values are project choices (assumptions) with the reason as comment.
run: tecs
description: TECS speed and path tracking on the approach, thesis Table 6.3 (reconstructed)
modules: [setups.autoland_landing]
tunables:
  tecs_K_TP:  {start: 1.0, lower: 0.05, upper: 5.0,  unit: 1/rad,     description: thrust per energy-rate error}
  tecs_K_TI:  {start: 0.3, lower: 0.02, upper: 3.0,  unit: 1/(rad s), description: thrust per integrated energy-rate error}
  tecs_K_EP:  {start: 1.0, lower: 0.05, upper: 5.0,  unit: rad/rad,   description: pitch per distribution error}
  tecs_K_EI:  {start: 0.3, lower: 0.02, upper: 3.0,  unit: 1/s,       description: pitch per integrated distribution error}
  tecs_K_F:   {start: 1.0, lower: 0.5,  upper: 1.9,  unit: "1",       description: priority gain (path)}
  tecs_K_V:   {start: 0.1, lower: 0.02, upper: 1.0,  unit: 1/s,       description: commanded acceleration per speed error}
  tecs_tau_V: {start: 5.0, lower: 0.5,  upper: 20.0, unit: s,         description: V'/g complementary filter time constant}
cases:
  nominal: {params: {}}
analyses:
  gamma: {function: "setups.autoland_landing:approach", batched: true,
          args: {sim: gamma, duration: 35.0}}
  speed: {function: "setups.autoland_landing:approach", batched: true, args: {sim: speed, duration: 35.0}}
  turbulence: {function: "setups.autoland_landing:approach", batched: true,
               args: {sim: turbulence, duration: 35.0, seed: 1}}
  lin: {function: "setups.autoland_linear:approach_loop", batched: true}
setups:
  tecs:
    tunables: [tecs_K_TP, tecs_K_TI, tecs_K_EP, tecs_K_EI, tecs_K_F, tecs_K_V, tecs_tau_V]
    # the SCA inner loops at the SCA runs' results (paths relative to this file)
    hold: [{from: results/sca_lateral.result.json}, {from: results/sca_longitudinal.result.json}]
    criteria:
      # a transport's path response: 4 s good, 8 s bad (assumption)
      GArt: {analysis: gamma, function: "criteria.time:rise_time", args: {signal: gamma}, unit: s,
             good_high: 4.0, bad_high: 8.0, description: "rise time of gamma, 1 deg step"}
      GAos: {analysis: gamma, function: "criteria.time:overshoot", args: {signal: gamma}, unit: "%",
             good_high: 5.0, bad_high: 15.0, description: overshoot of gamma}
      GAst: {analysis: gamma, function: "criteria.time:settling_time", args: {signal: gamma, threshold: 0.05}, unit: s,
             good_high: 10.0, bad_high: 20.0, description: "settling time of gamma (5 % band)"}
      # speed: slower than the path (the energy must be exchanged through thrust): 8 s good, 15 s bad
      VArt: {analysis: speed, function: "criteria.time:rise_time", args: {signal: Vcas}, unit: s,
             good_high: 8.0, bad_high: 15.0, description: "rise time of Vcas, 5 m/s step"}
      VAos: {analysis: speed, function: "criteria.time:overshoot", args: {signal: Vcas}, unit: "%",
             good_high: 5.0, bad_high: 15.0, description: overshoot of Vcas}
      VAst: {analysis: speed, function: "criteria.time:settling_time", args: {signal: Vcas, threshold: 0.05}, unit: s,
             good_high: 15.0, bad_high: 25.0, description: "settling time of Vcas (5 % band)"}
      # decoupling, the point of TECS: 1 m/s per deg (57 (m/s)/rad) good, 3 m/s per deg bad
      GAVA: {analysis: gamma, function: "criteria.time:coupling", args: {signal: Vcas, reference: gamma},
             unit: (m/s)/rad, good_high: 57.3, bad_high: 172.0, description: speed excursion per unit gamma command}
      # 0.2 deg of path per 5 m/s good, 0.5 deg bad
      VAGA: {analysis: speed, function: "criteria.time:coupling", args: {signal: gamma, reference: Vcas},
             unit: rad/(m/s), good_high: 0.0007, bad_high: 0.00175, description: gamma excursion per unit speed command}
      # throttle lever activity in turbulence (thesis Fig. 6.16): 0.5 deg/s good, 1 deg/s bad (assumption)
      dTHR: {analysis: turbulence, function: "criteria.landing:activity", args: {signal: thr1, after: 5.0},
             unit: rad/s, good_high: 0.0087, bad_high: 0.0175, description: mean absolute throttle rate in turbulence}
      THRturb: {analysis: turbulence, function: "criteria.landing:activity", args: {signal: cmd_dth1_c, after: 5.0},
                unit: rad/s, role: passive, description: mean absolute throttle command rate in turbulence}
      THCturb: {analysis: turbulence, function: "criteria.landing:activity", args: {signal: ctrl_theta_ref, after: 5.0},
                unit: rad/s, role: passive, description: mean absolute pitch command rate in turbulence}
      # stability margins and damping of the approach as the SCA's (the thesis's scaling example, Sec. 6.4): 6 dB good,
      # 4 dB bad; 60 deg good, 45 deg bad; damping 0.5 good, 0.4 bad. At the speed sensor (the loop TECS closes)
      gmSV: {analysis: lin, function: "criteria.linear:gain_margin_db", args: {break_at: Vcas}, unit: "dB",
             good_low: 6.0, bad_low: 4.0, description: gain margin at the speed sensor (Vcas)}
      pmSV: {analysis: lin, function: "criteria.linear:phase_margin_deg", args: {break_at: Vcas}, unit: "deg",
             good_low: 60.0, bad_low: 45.0, description: phase margin at the speed sensor (Vcas)}
      # at the throttle actuator (engine 1; engine 2's loop closed)
      gmAD: {analysis: lin, function: "criteria.linear:gain_margin_db", args: {break_at: dth1_c}, unit: "dB",
             good_low: 6.0, bad_low: 4.0, description: gain margin at the throttle actuator (dth1_c)}
      pmAD: {analysis: lin, function: "criteria.linear:phase_margin_deg", args: {break_at: dth1_c}, unit: "deg",
             good_low: 60.0, bad_low: 45.0, description: phase margin at the throttle actuator (dth1_c)}
      # the longitudinal closed-loop modes of the approach (integrators excluded); the lateral ones are the
      # SCA's and the localiser's, which TECS's tunables do not move
      DAMP: {analysis: lin, function: "criteria.linear:min_damping",
             args: {states: [u, w, q, theta, h, dT, thr1, thr2, dth1, dth2, int_q, alpha_filter, tecs_int_E, tecs_int_D,
                             tecs_V_hat, gs_dh_hat]},
             unit: "-", good_low: 0.5, bad_low: 0.4, description: minimum damping of the longitudinal closed-loop modes}
# SQP gets from the start (2.2) to about 0.75 (VArt against VAGA: a faster speed loop kicks the path);
# the pattern search then finds the path-priority corner (K_F near 1.7, low K_EP) at about 0.5
steps:
  - {name: sqp, setups: [tecs], solver: {method: sqp, max_evals: 200, options: {fd_step: 0.01}}}
  - {name: pattern, setups: [tecs], solver: {method: pattern, max_evals: 300}}
