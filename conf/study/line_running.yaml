# Paper §4.2 as the paper ran it: the car runs the WHOLE line while the record plays, entering
# it at each of t0_s; cube (t0, scale), the limit line is the amplitude-factor ladder; each case
# stores whether and where (chainage x_derail) the car derails. `railsweep line mode=running`
# runs it with the screening and the Fig. 11 comparison; `railsweep run study=line_running`
# runs it alone. Grid defaults: the shipped SYNTHETIC line (conf/line/synthetic-5km.yaml).
names: [line_running]
