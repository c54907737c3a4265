# One static library per layer, each depending only on the layers below it:
#   common <- model <- analysis <- control <- navigation <- sim <- identification, study, bridge <- suite,
#   learn <- io <- report, web, app
# and rovbench::rovbench, all of them. Public headers are in include/rovbench/<layer>/.

# add_rovbench_layer(NAME SOURCES ... [PUBLIC deps ...] [PRIVATE deps ...]): rovbench::NAME.
function(add_rovbench_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(rovbench_${name} STATIC ${L_SOURCES})
  add_library(rovbench::${name} ALIAS rovbench_${name})
  set_target_properties(rovbench_${name} PROPERTIES EXPORT_NAME ${name})
  target_compile_features(rovbench_${name} PUBLIC cxx_std_20)
  target_include_directories(rovbench_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(rovbench_${name} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE})
  set_property(GLOBAL APPEND PROPERTY ROVBENCH_LAYERS rovbench_${name})
endfunction()

add_subdirectory(common)
add_subdirectory(model)
add_subdirectory(analysis)
add_subdirectory(control)
add_subdirectory(navigation)
add_subdirectory(sim)
add_subdirectory(identification)
add_subdirectory(study)
add_subdirectory(bridge)
add_subdirectory(learn)
add_subdirectory(suite)
add_subdirectory(io)
add_subdirectory(report)
add_subdirectory(web)
add_subdirectory(app)

# Everything: what the command line, the Python module and most users link.
add_library(rovbench_all INTERFACE)
add_library(rovbench::rovbench ALIAS rovbench_all)
set_target_properties(rovbench_all PROPERTIES EXPORT_NAME rovbench)
target_link_libraries(rovbench_all INTERFACE rovbench::app rovbench::report rovbench::web rovbench::learn)
set_property(GLOBAL APPEND PROPERTY ROVBENCH_LAYERS rovbench_all)
