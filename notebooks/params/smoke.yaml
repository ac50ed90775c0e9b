# A tiny, fast parameter set for the tests: few sizes, the fast preset, no DEM.
f: 0.75
alpha_deg: 15.0
points: 12
preset: fast
dem: false
