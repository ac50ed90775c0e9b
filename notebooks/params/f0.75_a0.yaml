f: 0.75
alpha_deg: 0
