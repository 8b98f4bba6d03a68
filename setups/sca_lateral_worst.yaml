# Lateral SCA with automatic case selection (docs/worst-case.md): the set-up of setups/sca_lateral.yaml
# (thesis Table 5.1), but the model cases 2 to 4 are not written by hand: step controller1 tunes the
# gains on the nominal case, then its worst_case loop grids the 512 corners of the 9 most influential
# lateral tolerances (the ranking of the hand study in setups/sca_lateral.yaml; the RCAM's ranges from
# its parameter table, uncertain_from: rcam), adds the worst corner as a case, re-tunes, three rounds,
# and checks the design on fresh corners and random points of the box (seed 1). Step controller3 tunes
# gains and p*_u on the nominal case and the three added ones (the thesis's controller 3).
# Tunables, analyses and criteria are those of setups/sca_lateral.yaml (include:); only the cases, the
# uncertain box and the steps are this file's.
run: sca_lateral_worst
description: lateral SCA (NDI) of the RCAM, thesis Table 5.1, worst cases chosen by the loop
include: [sca_lateral.yaml]
modules: [setups.sca_figures]
cases:
  # nominal loading: 120 t, x_cg 0.23, z_cg 0.10 (rcam.md sec. 1), all tolerances 1
  nominal: {params: {mass: 120000.0}}
uncertain_from: rcam
steps:
  # pattern search as in setups/sca_lateral.yaml (kinked time criteria)
  - {name: controller1, setups: [sca], cases: [nominal], solver: {method: pattern, max_evals: 400},
     worst_case: {parameters: [tol_Cl_p, tol_Ixx, tol_Cn_p, tol_Cl_dA, tol_Cn_dR, tol_CY_beta, tol_Cl_beta,
                               tol_Cn_r, tol_Cl_dR], rounds: 3, method: corners}}
  - {name: controller3, setups: [sca, sca_inverse], cases: [nominal, added], solver: {method: pattern, max_evals: 800}}
report:
  figures: [sca_fresh_damping]
