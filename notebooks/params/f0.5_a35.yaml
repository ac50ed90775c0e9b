f: 0.5
alpha_deg: 35
# not at rest without flow: the DEM particle first settles to where it rests
dem_settle: true
