# All three studies of paper Table 1 (209,790 cases with preset=paper).
defaults:
  - vibration
  - differential
  - coupled
  - _self_
names: [vibration, differential, coupled]
