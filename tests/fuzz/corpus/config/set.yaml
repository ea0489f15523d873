--set laser.lambda=0.8
--set stereo.model.see_through_slices=7
--set laser={lambda: 0.6, max_range_m: 40}
laser:
  max_range_m: 30
eval:
  tolerance_m: 0.4
