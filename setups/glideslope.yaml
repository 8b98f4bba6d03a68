# Glide slope mode (thesis Sec. 6.3, Fig. 6.6, eq. 6.6; Table 6.4 as reconstructed in
# docs/autoland-setups.md "Set-up glide slope"): the height gain K_h and the complementary filter's tau_h
# tuned on the Monte Carlo landings the flare set-up flies (400 per design, common random numbers,
# statistics between 10 s after the start and each landing's flare initiation), and on the capture/offset
# step (sim 1): in calm air the glide-path reference steps 10 m above the beam 5 s after engagement
# (gs_ref_offset of models/laws/glideslope.py; the landings start trimmed on the beam), GSrt, GSos, GSst
# on the antenna's height above the beam. The SCA gains are held at the SCA runs' results (hold:
# the committed setups/results/sca_lateral.result.json and setups/results/sca_longitudinal.result.json),
# TECS at its documented start values (models/laws/tecs.py).
# Good/bad values are project choices (assumptions) with the reason as comment.
run: glideslope
description: glide slope mode on 400 Monte Carlo approaches, thesis Table 6.4 (reconstructed)
modules: [setups.autoland_landing, setups.landing_views]
tunables:
  gs_K_h:   {start: 0.15, lower: 0.02, upper: 1.0,  unit: 1/s, description: vertical speed per metre below the beam}
  gs_tau_h: {start: 4.0,  lower: 0.5,  upper: 20.0, unit: s,   description: complementary vertical-speed filter time constant}
cases:
  nominal: {params: {}}
analyses:
  mc: {function: "setups.autoland_landing:monte_carlo", batched: true, cost: expensive,
       args: {n: 400, seed: 1, duration: 80.0, x_start: -3500.0}}
  step: {function: "setups.autoland_landing:approach", batched: true,
         args: {sim: gs_offset, duration: 40.0}}
setups:
  glideslope:
    tunables: [gs_K_h, gs_tau_h]
    # the SCA inner loops at the SCA runs' results (paths relative to this file)
    hold: [{from: results/sca_lateral.result.json}, {from: results/sca_longitudinal.result.json}]
    criteria:
      # capture/offset step of 10 m: eq. 6.6 closes the beam with about 1 / K_h (6.7 s at the start value),
      # a first-order 10-90 % rise of 2.2 / K_h; 8 s good (a brisk capture), 15 s bad (still half a dot
      # off the new path after 10 s, assumption)
      GSrt: {analysis: step, function: "criteria.time:rise_time", args: {signal: gs_height}, unit: s,
             good_high: 8.0, bad_high: 15.0, description: "rise time of the height above the beam, 10 m offset step"}
      # an overshoot below/through the beam costs obstacle clearance: 5 % good, 15 % bad (assumption)
      GSos: {analysis: step, function: "criteria.time:overshoot", args: {signal: gs_height}, unit: "%",
             good_high: 5.0, bad_high: 15.0, description: overshoot of the height above the beam}
      # settled (10 % band: the ILS distance estimate from the barometric height leaves a drift of a few
      # per cent as the aircraft closes in) within 20 s good, 30 s bad (a 35 s approach segment, assumption)
      GSst: {analysis: step, function: "criteria.time:settling_time", args: {signal: gs_height, threshold: 0.1},
             unit: s, good_high: 20.0, bad_high: 30.0,
             description: "settling time of the height above the beam (10 % band)"}
      # the worst landing: within 5 m of the beam good, 10 m bad (wind shear cases dominate, thesis)
      maxGLDdev:   {analysis: mc, function: "criteria.landing:maximum", args: {name: maxGLDdev}, unit: m,
                    good_high: 5.0, bad_high: 10.0, description: largest per-landing glide-path deviation}
      # low down the path must be tighter: 2 m good, 4 m bad below 50 m radio height
      maxGLDdev50: {analysis: mc, function: "criteria.landing:maximum", args: {name: maxGLDdev50}, unit: m,
                    good_high: 2.0, bad_high: 4.0, description: largest deviation below 50 m radio height}
      meanGLDdev:  {analysis: mc, function: "criteria.montecarlo:mean", args: {name: meanGLDdev}, unit: m,
                    good_high: 1.0, bad_high: 2.0, description: mean per-landing mean deviation}
      # passenger comfort: 2 deg good, 4 deg bad of pitch about its mean
      maxTHEdev:   {analysis: mc, function: "criteria.landing:maximum", args: {name: maxTHEdev}, unit: rad,
                    good_high: 0.0349, bad_high: 0.0698, description: largest pitch deviation from its mean}
      # speed about V_app (5 s filter): 3 m/s good, 5 m/s bad
      maxVCdev:    {analysis: mc, function: "criteria.landing:maximum", args: {name: maxVCdev}, unit: m/s,
                    good_high: 3.0, bad_high: 5.0, description: largest deviation of filtered Vcas from V_app}
      THcmd:       {analysis: mc, function: "criteria.montecarlo:mean", args: {name: THcmd}, unit: rad/s,
                    role: passive, description: mean RMS pitch command rate}
      FAILmc:      {analysis: mc, function: "criteria.montecarlo:failed_fraction", args: {name: x_td}, unit: "-",
                    role: inequality, demand: 0.0,
                    description: "share of landings that diverged, did not trim or did not touch down"}
steps:
  - {name: pattern_100, setups: [glideslope], analyses: {mc: {args: {n: 100}}}, solver: {method: pattern, max_evals: 60}}
