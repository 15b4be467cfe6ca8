closure: mu(I) = mu_s + (mu_2 - mu_s) / (1 + I0 / I); phi(I) = phi_max - b I
mu_s:
  value: 0.3345298595433084
  std: 0.007823366069666443
mu_2:
  value: 0.7213592086072619
  std: 0.045747816469466816
I0:
  value: 0.3589736630379622
  std: 0.08806852761404532
phi_max:
  value: 0.5896487687406169
  std: 0.00034958722734594535
b:
  value: 0.15843759282933673
  std: 0.0017122468814791858
definitions: mu = -sigma_xz / sigma_zz, P = sigma_zz, I = gamma_dot d / sqrt(P / rho_s),
  gamma_dot = du/dz of the time- and x-averaged coarse-grained profile (Gaussian kernel,
  w = 1 d); bulk = 4 d from base and surface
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
