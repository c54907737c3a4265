# The plant, the integrators (Boost.Odeint, header-only and public through sim/integrator.h), open
# and closed loop, live runs and closed-loop metrics.
add_rovbench_layer(sim
  SOURCES scenario.cc current.cc tether.cc plant.cc simulator.cc closed_loop.cc control_scenario.cc live.cc metrics.cc
  PUBLIC rovbench::control rovbench::navigation Boost::headers
  PRIVATE fmt::fmt)
