# a synthetic mapping camera (scripts/make_raw_samples.py)
focal: 152.1            # c, mm
principal_point: [0.012, -0.008]  # mm
fiducials:                # calibrated, mm
  "1": [-110.000, 0.000]
  "2": [110.000, 0.000]
  "3": [0.000, 110.000]
  "4": [0.000, -110.000]
  "5": [-106.000, -106.000]
  "6": [106.000, 106.000]
  "7": [-106.000, 106.000]
  "8": [106.000, -106.000]
radial:                   # the distortion dr = r (k0 + k1 r^2 + ...), outward +
  k: [-4.0e-05, 6.0e-09, -2.0e-13, 0.0e+00]
decentering: {p1: 2.0e-07, p2: -1.5e-07}
refraction: {flying_height: 3000, terrain_height: 400}  # m above the datum
