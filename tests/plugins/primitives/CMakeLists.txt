ttsim_test(primitives_test
  SOURCES
    phase_test.cc
    primitive_test.cc
    imitation_test.cc
    serialization_test.cc
    study_test.cc
  LIBS ttsim_primitives ttsim_engine)
target_compile_definitions(primitives_test PRIVATE TTSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Proves the per-tick path allocates nothing: the primitive's sources are compiled here with
# EIGEN_RUNTIME_NO_MALLOC (Eigen then checks set_is_malloc_allowed at every allocation), and the
# test also counts global operator new calls.
ttsim_test(primitives_no_malloc_test
  SOURCES
    no_malloc_test.cc
    ${PROJECT_SOURCE_DIR}/plugins/primitives/phase.cc
    ${PROJECT_SOURCE_DIR}/plugins/primitives/quintic.cc
    ${PROJECT_SOURCE_DIR}/plugins/primitives/primitive.cc
  LIBS ttsim_proto Eigen3::Eigen)
target_include_directories(primitives_no_malloc_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(primitives_no_malloc_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
