# The plant, the integrators (Boost.Odeint, header-only and public through sim/integrator.h), open
# and closed loop, live runs and closed-loop metrics.
add_rovbench_layer(sim
  SOURCES scenario.cc current.cc tether.cc plant.cc simulator.cc closed_loop.cc control_scenario.cc live.cc metrics.cc
          batch_plant.cc batch_closed_loop.cc batch_kernel_sse2.cc batch_kernel_avx2.cc batch_kernel_avx512.cc
  PUBLIC rovbench::control rovbench::navigation Boost::headers
  PRIVATE fmt::fmt)
target_include_directories(rovbench_sim SYSTEM PRIVATE ${XSIMD_INCLUDE_DIR})
# The batched plant's kernel once per instruction set; batch_plant.cc picks one at run time
# (xsimd::dispatch), so the library stays portable x86-64 (SSE2) everywhere else. The kernel units
# share no inline code with the rest of the library; what they share among themselves (xsimd's scalar
# trigonometric range reduction) the linker takes from the first unit, the SSE2 one, which is why it
# is listed first; tests/sim/check_batch_kernels.sh checks the linked program for that.
# -Wno-maybe-uninitialized: GCC 12's own avx512fintrin.h trips it (_mm512_undefined_pd).
set_source_files_properties(batch_kernel_avx2.cc PROPERTIES COMPILE_OPTIONS "-mavx2")
set_source_files_properties(batch_kernel_avx512.cc PROPERTIES COMPILE_OPTIONS "-mavx512f;-Wno-maybe-uninitialized")
