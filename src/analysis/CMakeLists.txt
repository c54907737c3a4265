# Linear models and their analysis; SLICOT and LAPACK for zeros and minimal realisations.
add_rovbench_layer(analysis
  SOURCES state_space.cc book_linear.cc linearize.cc properties.cc frequency.cc interaction.cc
          time_response.cc report.cc linear_prediction.cc
  PUBLIC rovbench::model
  PRIVATE fmt::fmt ${SLICOT_LIBRARY} LAPACK::LAPACK gfortran)
