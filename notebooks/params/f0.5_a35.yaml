f: 0.5
alpha_deg: 35
