schema: slumplab-closure
version: 1
kind: dry
closure: mu(I) = mu_s + (mu_2 - mu_s) / (1 + I0 / I); phi(I) = phi_max - b I
mu_s:
  value: 0.3471093188282254
  std: 0.01656658183866989
mu_2:
  value: 0.7456421874102988
  std: 0.05603425787632155
I0:
  value: 0.2992656469799789
  std: 0.1084493017390851
phi_max:
  value: 0.5898215227802655
  std: 0.0003943488313618591
b:
  value: 0.15626008962207616
  std: 0.0017187143125085881
definitions: mu = sqrt(J2) / p, p = tr(sigma) / 3 (invariant form), I = gamma_dot
  d / sqrt(P / rho_s), gamma_dot = du/dz of the time- and x-averaged coarse-grained
  profile (Gaussian kernel, w = 1 d); bulk = 4 d from base and surface
stress_form: invariant
uncertainty: standard deviation over 500 bootstrap resamplings of the time blocks
  of each run (0 failed fits dropped)
runs:
- run: runs/incline-calibration/angle_deg_22
  angle_deg: 22.0
  tan_theta: 0.4040262258351568
  mu_bulk: 0.40282388313771217
  mu_error: -0.00297590260374625
  I_bulk: 0.07544105969834244
  phi_bulk: 0.578347044204938
  n_blocks: 5
  n_depths: 13
  bagnold_r2: 0.9963145269149929
- run: runs/incline-calibration/angle_deg_24
  angle_deg: 24.0
  tan_theta: 0.4452286853085362
  mu_bulk: 0.4451162626873833
  mu_error: -0.0002525053413281464
  I_bulk: 0.1489788805064255
  phi_bulk: 0.5654788270753287
  n_blocks: 5
  n_depths: 13
  bagnold_r2: 0.999438445340923
- run: runs/incline-calibration/angle_deg_26
  angle_deg: 26.0
  tan_theta: 0.48773258856586144
  mu_bulk: 0.49029894758626447
  mu_error: 0.00526181575840412
  I_bulk: 0.23800674471475874
  phi_bulk: 0.5517721308786774
  n_blocks: 5
  n_depths: 14
  bagnold_r2: 0.9998182735912096
- run: runs/incline-calibration/angle_deg_28
  angle_deg: 28.0
  tan_theta: 0.5317094316614788
  mu_bulk: 0.5252406440181353
  mu_error: -0.012166020119541376
  I_bulk: 0.34615262789117385
  phi_bulk: 0.5349444028546657
  n_blocks: 5
  n_depths: 14
  bagnold_r2: 0.999552073905105
runs_left_out: []
angles_deg:
- 22.0
- 24.0
- 26.0
- 28.0
grains:
  diameter: 0.002
  size_spread: 0.1
  density: 2500
  young_modulus: 5000000.0
  poisson_ratio: 0.3
  restitution: 0.5
  friction: 0.5
  rolling_friction: 0.0
base:
  friction: 0.5
  rough: true
fluid: air
provenance:
  command: python -m analysis fit runs/incline-calibration/angle_deg_22 runs/incline-calibration/angle_deg_24
    runs/incline-calibration/angle_deg_26 runs/incline-calibration/angle_deg_28 --invariant
    --out docs/data/closure_incline_invariant.yaml --plots runs/incline-calibration/invariant
  code: cf4491866e48+modified
  date: '2026-12-16T20:47:14Z'
