# Controller 3 of setups/sca_lateral.yaml re-tuned with a guaranteed damping (docs/robustness.md): the
# peak mu upper bound along the 0.4 sector line over the 14-tolerance box must stay below 1 (every model
# of the box keeps its lateral damping above 0.4), while the loop margins at the actuators and sensors of
# the nominal case keep their Table 5.1 demands. Start: controller 3 of setups/results/sca_lateral.result.json
# (guaranteed damping 0.394 there). The time-response criteria of the full set-up are not part of this
# short step.
run: sca_lateral_mu
description: lateral SCA controller 3 re-tuned for guaranteed damping 0.4 over the tolerance box (mu)
modules: [setups.sca_lateral]
tunables:
  # starts: controller 3 of setups/results/sca_lateral.result.json; bounds as setups/sca_lateral.yaml
  sca_K_phi: {start: 0.819405, lower: 0.3, upper: 3.0, unit: 1/s}
  sca_K_psi: {start: 0.3812, lower: 0.05, upper: 1.5, unit: 1/s}
  sca_Kpp: {start: 3.520755, lower: 0.5, upper: 6.0, unit: 1/s}
  sca_Kip: {start: 0.945, lower: 0.0, upper: 3.0, unit: 1/s^2}
  sca_Kpr: {start: 1.427125, lower: 0.5, upper: 6.0, unit: 1/s}
  sca_Kir: {start: 0.471, lower: 0.0, upper: 3.0, unit: 1/s^2}
  sca_w_phi: {start: 0.859925, lower: 0.5, upper: 2.0, unit: rad/s}
  ndi_tol_CY_beta: {start: 0.82, lower: 0.7, upper: 1.3, unit: "-"}
  ndi_tol_Cl_beta: {start: 1.3, lower: 0.7, upper: 1.3, unit: "-"}
  ndi_tol_Cn_beta: {start: 1.0, lower: 0.7, upper: 1.3, unit: "-"}
  ndi_tol_Cl_p: {start: 1.0, lower: 0.7, upper: 1.3, unit: "-"}
  ndi_tol_Cl_r: {start: 1.0, lower: 0.7, upper: 1.3, unit: "-"}
  ndi_tol_Cn_p: {start: 1.0, lower: 0.7, upper: 1.3, unit: "-"}
  ndi_tol_Cn_r: {start: 1.06, lower: 0.7, upper: 1.3, unit: "-"}
  ndi_tol_Cn_dR: {start: 0.94, lower: 0.7, upper: 1.3, unit: "-"}
cases:
  # nominal loading: 120 t, x_cg 0.23, z_cg 0.10 (rcam.md sec. 1), all tolerances 1
  nominal: {params: {mass: 120000.0}}
analyses:
  lin: {function: "setups.sca_lateral:linear"}
  # the closed loop as an LFT over the box of setups/sca_lateral.yaml's uncertain: block
  box: {function: "models.lft.scenario:level_flight_loop", args: {corners_checked: 0, box: {
        tol_CY_beta: [0.7, 1.3], tol_CY_dR: [0.7, 1.3], tol_Cl_beta: [0.7, 1.3], tol_Cl_p: [0.7, 1.3],
        tol_Cl_r: [0.7, 1.3], tol_Cl_dA: [0.7, 1.3], tol_Cl_dR: [0.7, 1.3], tol_Cn_beta: [0.7, 1.3],
        tol_Cn_p: [0.7, 1.3], tol_Cn_r: [0.7, 1.3], tol_Cn_dR: [0.7, 1.3], tol_Ixx: [0.9, 1.1],
        tol_Izz: [0.9, 1.1], tol_Ixz: [0.7, 1.3]}}}
setups:
  sca_mu:
    tunables: [sca_K_phi, sca_K_psi, sca_Kpp, sca_Kip, sca_Kpr, sca_Kir, sca_w_phi, ndi_tol_CY_beta, ndi_tol_Cl_beta,
               ndi_tol_Cn_beta, ndi_tol_Cl_p, ndi_tol_Cl_r, ndi_tol_Cn_p, ndi_tol_Cn_r, ndi_tol_Cn_dR]
    criteria:
      # below 1: no model of the box has a lateral mode damped less than 0.4 (the damp criterion's bad value)
      mudamp: {analysis: box, function: "criteria.mu:sector_mu", unit: "-",
               args: {zeta: 0.4, states: [v, p, r, phi, psi, dA, dR, int_p, int_r, beta_hat, beta_int]},
               good_high: 0.9, bad_high: 1.0, description: "peak mu on the 0.4 damping sector over the box"}
      # as setups/sca_lateral.yaml (Table 5.1 demands), nominal case
      gmada: {analysis: lin, function: "criteria.linear:gain_margin_db", args: {break_at: dA_c}, unit: "dB",
               good_low: 6.0, bad_low: 4.0, role: inequality}
      pmada: {analysis: lin, function: "criteria.linear:phase_margin_deg", args: {break_at: dA_c}, unit: "deg",
               good_low: 60.0, bad_low: 45.0, role: inequality}
      gmadr: {analysis: lin, function: "criteria.linear:gain_margin_db", args: {break_at: dR_c}, unit: "dB",
               good_low: 6.0, bad_low: 4.0, role: inequality}
      pmadr: {analysis: lin, function: "criteria.linear:phase_margin_deg", args: {break_at: dR_c}, unit: "deg",
               good_low: 60.0, bad_low: 45.0, role: inequality}
      damp: {analysis: lin, function: "criteria.linear:min_damping", args: {states: [v, p, r, phi, psi, dA, dR, int_p, int_r, beta_hat, beta_int]}, unit: "-",
               good_low: 0.5, bad_low: 0.4, role: inequality}
steps:
  - {name: guaranteed, setups: [sca_mu], solver: {method: pattern, max_evals: 40}}
