# Monte Carlo landings of the RCAM with the stand-in autopilot (setups/landing_standin.py).
# The stand-in's pitch and flare gains are tuned so that the touchdown distance and sink rate meet
# their 1e-6 limits (thesis Sec. 6.4, eq. 6.8; docs/autoland-setups.md: touchdown within 60 to
# 900 m past the threshold; sink rate below the structural 3.05 m/s assumed for the RCAM), over 400
# landings of the autoland Monte Carlo set with common random numbers (the same draws, wind and noise
# at every design). Step 1: SQP on 100 landings; step 2: pattern search on all 400 (Monte Carlo
# criteria are noisy to a gradient method). The landings of a batch fly as one compiled simulation.
run: landing_standin
description: stand-in autopilot, pitch and flare gains, 400 Monte Carlo landings per design
modules: [setups.landing_standin]
tunables:
  ap_K_theta:   {start: 2.0,  lower: 0.5, upper: 6.0,  unit: rad/rad,     description: tailplane per pitch attitude error}
  ap_K_q:       {start: 1.0,  lower: 0.2, upper: 4.0,  unit: rad/(rad/s), description: tailplane per pitch rate}
  ap_K_flare:   {start: 3.0,  lower: 0.5, upper: 8.0,  unit: rad/rad,     description: pitch command per path error in the flare}
  ap_H_flare:   {start: 15.0, lower: 8.0, upper: 25.0, unit: m,           description: radio height of flare initiation}
  ap_tau_flare: {start: 3.5,  lower: 1.5, upper: 8.0,  unit: s,           description: time constant of the exponential flare}
cases:
  nominal: {params: {}}
analyses:
  mc: {function: "setups.landing_standin:landings", batched: true, cost: expensive,
       args: {n: 400, seed: 1, duration: 80.0, x_start: -3500.0}}
setups:
  flare:
    tunables: [ap_K_theta, ap_K_q, ap_K_flare, ap_H_flare, ap_tau_flare]
    criteria:
      meanXTD:   {analysis: mc, function: "criteria.montecarlo:mean", args: {name: x_td}, unit: m,
                  good_low: 250.0, bad_low: 200.0, good_high: 450.0, bad_high: 550.0,
                  description: mean touchdown distance past the threshold}
      stdevXTD:  {analysis: mc, function: "criteria.montecarlo:stdev", args: {name: x_td}, unit: m, role: passive,
                  description: standard deviation of the touchdown distance}
      limXTD:    {analysis: mc, function: "criteria.montecarlo:limit_value", args: {name: x_td, probability: 1.0e-6},
                  unit: m, good_high: 800.0, bad_high: 900.0,
                  description: touchdown distance exceeded with probability 1e-6 (normal assumption)}
      limXTDlow: {analysis: mc, function: "criteria.montecarlo:limit_value",
                  args: {name: x_td, probability: 1.0e-6, side: lower}, unit: m, good_low: 100.0, bad_low: 60.0,
                  description: touchdown distance undershot with probability 1e-6}
      meanVZTD:  {analysis: mc, function: "criteria.montecarlo:mean", args: {name: vz_td}, unit: m/s,
                  good_high: 1.0, bad_high: 1.5, description: mean sink rate at touchdown}
      stdevVZTD: {analysis: mc, function: "criteria.montecarlo:stdev", args: {name: vz_td}, unit: m/s, role: passive,
                  description: standard deviation of the sink rate at touchdown}
      limVZTD:   {analysis: mc, function: "criteria.montecarlo:limit_value", args: {name: vz_td, probability: 1.0e-6},
                  unit: m/s, good_high: 2.5, bad_high: 3.05,
                  description: sink rate exceeded with probability 1e-6}
      FAIL:      {analysis: mc, function: "criteria.montecarlo:failed_fraction", args: {name: x_td}, unit: "-",
                  good_high: 0.0, bad_high: 0.02, role: inequality,
                  description: "share of landings that diverged, did not trim or did not touch down"}
steps:
  - {name: sqp_100, setups: [flare], analyses: {mc: {args: {n: 100}}},
     solver: {method: sqp, max_evals: 40, options: {fd_step: 0.01}}}
  - {name: pattern_400, setups: [flare], solver: {method: pattern, max_evals: 60}}
