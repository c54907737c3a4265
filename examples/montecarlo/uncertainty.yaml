# An uncertainty description for `rovbench montecarlo --uncertainty` (docs/montecarlo.md).
#
# Each key names a parameter (or a group of them) and gives one distribution:
#   relative_uniform: r           value = centre (1 + r d),  d uniform in (-1, 1)
#   absolute_uniform: a           value = centre + a d
#   relative_normal: s            value = centre (1 + s d),  d standard normal
#   absolute_normal: s            value = centre + s d
#   relative_truncated_normal: s  the normal restricted to |d| <= truncate_sigmas (default 2)
#   absolute_truncated_normal: s
# `centre` replaces the nominal value (from the vehicle or the scenario) as the distribution's centre.
# Units are SI: kg, kg m^2; N s/m, N m s/rad; N s^2/m^2, N m s^2/rad^2; m/s; rad.

# The book identifies added mass and damping with 8-28 % error (Tables 3.9-3.10): +-30 % uniform on
# every nonzero diagonal entry of M_A, D_L and D_Q (the default when no file is given).
added_mass: {relative_uniform: 0.3}
linear_damping: {relative_uniform: 0.3}
quadratic_damping: {relative_uniform: 0.3}

# A single entry overrides its group: here the yaw added mass gets a normal of 20 % standard
# deviation, truncated at 2 standard deviations (+-40 %, so it stays positive).
added_mass.r: {relative_truncated_normal: 0.2, truncate_sigmas: 2}

# The book's task is in still water; here a current of 0.2 m/s (standard deviation 0.05 m/s, truncated
# at 0.1 and 0.3 m/s so that it never reverses) ...
current.speed_m_s: {absolute_truncated_normal: 0.05, truncate_sigmas: 2, centre: 0.2}
# ... flowing towards any direction (from north towards east).
current.direction_rad: {absolute_uniform: 3.141592653589793}

# The vehicle starts with a heading error of up to +-0.2 rad (11.5 deg).
initial_state.psi: {absolute_uniform: 0.2}
