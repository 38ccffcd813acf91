# Analytic answers of element 0: final velocities (m/s) and spins (rad/s); dx (m)
# the distance it travels (rolling); overlap (m) at rest and the contacts it has
normal_damped:
  vx: 0.0
  vy: 0.0
  vz: 0.022548772644656427
  wx: 0.0
  wy: 0.0
  wz: 0.0
oblique_sliding:
  vx: 0.22
  vy: 0.0
  vz: 0.05
  wx: 0.0
  wy: 74.99999999999999
  wz: 0.0
oblique_sticking:
  vx: 0.010714285714285716
  vy: 0.0
  vz: 0.05
  wx: 0.0
  wy: 35.71428571428571
  wz: 0.0
rest_on_mesh:
  n_contacts: 1
  overlap: 1.0889388455872942e-08
rolling:
  dx: 0.004840472376514316
  vx: 0.14285714285714285
  vy: 0.0
  vz: 0.0
  wx: 0.0
  wy: 142.85714285714283
  wz: 0.0
