# rovbench vehicle patch (docs/file-formats.md): the base vehicle with these diagonal entries.
# rovbench identify drag --data /tmp/tmp.oAjLOe0iPi/u.csv
# least squares through the origin (Figs. 3.9-3.10) F = K_Q |v| v + K_L v on 3 points
#   quadratic damping K_Q [N s^2/m^2]: 105.1188158 (sd 0.0753)
#   linear damping K_L [N s/m]: 3.281394737 (sd 0.0399)
base: "built-in"
patch:
  linear_damping_si:
    u: 3.2813947368421132
  quadratic_damping_si:
    u: 105.1188157894737
