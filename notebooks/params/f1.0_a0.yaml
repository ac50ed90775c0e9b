f: 1.0
alpha_deg: 0
