# Analytic final velocities (vx, vy m/s; omega rad/s) of element 0; dx (m): the
# distance it travels (rolling)
normal_damped:
  omega: 0.0
  vx: 0.0
  vy: 0.022548772644656427
oblique_sliding:
  omega: -74.99999999999999
  vx: 0.22
  vy: 0.05
oblique_sticking:
  omega: -35.71428571428571
  vx: 0.010714285714285716
  vy: 0.05
rolling:
  dx: 0.004840472376514316
  omega: -142.85714285714283
  vx: 0.14285714285714285
  vy: 0.0
