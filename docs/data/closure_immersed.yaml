closure: mu(I) = mu_s + (mu_2 - mu_s) / (1 + I0 / I); phi(I) = phi_max - b I
mu_s:
  value: 0.3471093176149798
  std: 0.014316619573562232
mu_2:
  value: 0.745642183312534
  std: 0.04499691111310142
I0:
  value: 0.29926563908179005
  std: 0.08700751446278523
phi_max:
  value: 0.5898215228105317
  std: 0.00033651820103522146
b:
  value: 0.15626008976641487
  std: 0.0014395080195042775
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
  I_bulk: 0.07544105969834243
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
  phi_bulk: 0.5654788270753288
  n_blocks: 5
  n_depths: 13
  bagnold_r2: 0.999438445340923
- run: runs/incline-calibration/angle_deg_26
  angle_deg: 26.0
  tan_theta: 0.48773258856586144
  mu_bulk: 0.4902989475862644
  mu_error: 0.005261815758403898
  I_bulk: 0.23800674471475863
  phi_bulk: 0.5517721308786775
  n_blocks: 5
  n_depths: 14
  bagnold_r2: 0.9998182735912096
- run: runs/incline-calibration/angle_deg_28
  angle_deg: 28.0
  tan_theta: 0.5317094316614788
  mu_bulk: 0.5252406440181353
  mu_error: -0.012166020119541376
  I_bulk: 0.3461526278911738
  phi_bulk: 0.5349444028546656
  n_blocks: 5
  n_depths: 14
  bagnold_r2: 0.999552073905105
runs_left_out: []
angles_deg:
- 22.0
- 24.0
- 26.0
- 28.0
immersed:
  closure: mu(J) = mu_1 + (mu_2 - mu_1) / (1 + J0 / J) + J + 2.5 phi_m J^(1/2); phi(J)
    = phi_m / (1 + J^(1/2)) (Boyer et al. 2011); tan psi = K (phi - phi_eq(J)), phi_eq
    = phi(J) (Pailha & Pouliquen 2009)
  mu_1:
    value: 0.347109
    std: 1.1669016615529794e-15
    ci:
    - 0.347109
    - 0.347109
  mu_2:
    value: 0.5750523313179842
    std: 0.018816992985547683
    ci:
    - 0.5563751032661151
    - 0.5862027405448429
  J0:
    value: 0.0020531951038464673
    std: 0.0005281640082231084
    ci:
    - 0.0016581368228771021
    - 0.002393907366210659
  phi_m:
    value: 0.5940894871128769
    std: 0.0015920979870756072
    ci:
    - 0.5928064923595631
    - 0.5950200735452552
  K:
    value: 0.6491873910885033
    std: 0.5950403955728301
    ci:
    - 0.11156659735280922
    - 1.2431465217508966
  definitions: J = eta_f gamma_dot / P with P the particle (contact + kinetic) pressure
    of the coarse-grained stress; mu = |tau| / P; tan psi = div u_s / gamma_dot (positive
    when dilating), div u_s = -(1/phi) D phi / D t
  phi_eq: phi_fit
  dilatancy_in_friction: true
  contact_only: true
  uncertainty: 'bootstrap over 8 time blocks, 500 resamples (0 failed fits dropped):
    std and 68% percentile interval (ci)'
  n_points: 5300
  J_range:
  - 0.0003829823484988893
  - 0.016551142441874486
  runs:
  - runs/submerged/loose/cg
  - runs/submerged/dense/cg
