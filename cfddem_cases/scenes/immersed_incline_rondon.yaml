# Steady flow down a rough incline under Rondon et al. 2011's liquid, with their grains: the cell
# that measures the immersed closures mu(J), phi(J) (issue 12; docs/immersed-closures.md).
# 225 um glass beads (rho_s 2500 kg/m^3) in rho_f 1010 kg/m^3, eta 12.1 mPa s; a layer 20 d deep
# in a periodic cell 10 d long and 4 d wide (about 890 flowing grains), deposited through the
# liquid, then tilted.  The contacts: the default scene's friction and restitution, E = 0.5 MPa
# (overlap ~2e-3 d at the ~35 Pa at its base; the DEM step 3x the 5 MPa one, still below the bed limit).  cfddem_cases/batches/immersed_incline_calibration.yaml
# sweeps incline.angle_deg.
name: immersed-incline-rondon
geometry: incline
incline: {angle_deg: 30, depth: 0.0045, length: 0.00225, width: 0.0009}
base: {friction: 0.5, rough: true}
grains: {diameter: 0.000225, size_spread: 0.1, density: 2500, young_modulus: 5.0e5,
         poisson_ratio: 0.3, restitution: 0.5, friction: 0.5, rolling_friction: 0.0}
fluid: {name: rondon-liquid, density: 1010, viscosity: 0.0121}
run: {end_time: 2.0, sample_time: 0.5, output_interval: 0.02, steady_tolerance: 0.02}
fidelity: {timestep_factor: 0.2, drag_law: DiFelice}
