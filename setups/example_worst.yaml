# The worked example with automatic case selection (docs/worst-case.md): the uncertain box of gain and
# delay is wider than the hand-written family of setups/example.yaml. Step 1 tunes on the nominal case;
# step 2 ("robust") starts from it, finds the worst corner of the box, adds it as a case and re-tunes,
# up to three rounds, then checks the design on 16 corners and 16 random points of the box (another
# seed); step 3 re-tunes by pattern search on the nominal case and the cases step 2 added.
run: example_worst
description: PI controller on a second-order plant, worst cases of gain and delay found automatically
modules: [setups.example]
tunables:
  kp: {start: 1.0, lower: 0.01, upper: 10.0, scale: log, unit: "-", description: proportional gain}
  ki: {start: 0.5, lower: 0.0, upper: 5.0, unit: 1/s, description: integral gain}
cases:
  nominal: {params: {gain: 1.0, delay_s: 0.1}}
uncertain:
  gain: [0.4, 2.0]
  delay_s: [0.02, 0.16]
analyses:
  lin:  {function: "setups.example:linear_loop"}
  step: {function: "setups.example:step_response", args: {t_end: 10.0, n: 501}}
setups:
  loop:
    tunables: [kp, ki]
    criteria:
      DAMP:   {analysis: lin, function: "criteria.linear:min_damping", unit: "-",
               good_low: 0.7, bad_low: 0.5}
      gmU:    {analysis: lin, function: "criteria.linear:gain_margin_db", args: {break_at: u}, unit: dB,
               good_low: 6.0, bad_low: 4.0, role: inequality}
      OS:     {analysis: step, function: "criteria.time:overshoot", args: {signal: y}, unit: "%",
               good_high: 5.0, bad_high: 10.0}
      RT:     {analysis: step, function: "criteria.time:rise_time", args: {signal: y}, unit: s,
               good_high: 2.0, bad_high: 3.0, role: equality, target: 1.5, cases: [nominal]}
      effort: {analysis: step, function: "criteria.time:peak_abs", args: {signal: u}, unit: "-", role: passive}
steps:
  - {name: nominal, setups: [loop], cases: [nominal], solver: {method: sqp, max_evals: 300}}
  - {name: robust, setups: [loop], cases: [nominal],
     roles: {"loop.OS": inequality, "loop.RT": inequality},
     solver: {method: pattern, max_evals: 150},
     worst_case: {parameters: [gain, delay_s], rounds: 3, method: corners, max_corners: 16}}
  - {name: final, setups: [loop], cases: [nominal, added],
     roles: {"loop.OS": inequality, "loop.RT": inequality},
     solver: {method: pattern, max_evals: 100}}
