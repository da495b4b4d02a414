cmake_minimum_required(VERSION 3.20)
project(visgrad LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# The libFuzzer targets for the scene loader and the mesh readers (scripts/fuzz; off by default, outside CI): everything built with
# clang's coverage instrumentation, AddressSanitizer and UndefinedBehaviorSanitizer, any report fatal.
option(VISGRAD_FUZZ "build the libFuzzer targets visgrad_scene_loader_fuzz and visgrad_mesh_reader_fuzz (clang)" OFF)
if(VISGRAD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VISGRAD_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency comes from Debian 12 packages (scripts/install-deps).
find_package(embree 3 REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(CGAL REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(TBB REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(Boost REQUIRED)  # header-only: boost::container::small_vector

file(GLOB_RECURSE VISGRAD_CORE_SOURCES CONFIGURE_DEPENDS
  src/core/*.cpp src/scene/*.cpp src/render/*.cpp src/estimators/*.cpp src/metrics/*.cpp
  src/experiment/*.cpp src/optimize/*.cpp)
# The teapot's patch data is compiled into the library as a raw string literal in a generated source, so the
# binaries do not need the source tree at run time. Editing the data file re-runs this configure step.
set(VISGRAD_TEAPOT_DATA ${CMAKE_SOURCE_DIR}/data/utah-teapot-patches.txt)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${VISGRAD_TEAPOT_DATA})
file(READ ${VISGRAD_TEAPOT_DATA} VISGRAD_TEAPOT_PATCHES)
string(FIND "${VISGRAD_TEAPOT_PATCHES}" ")teapot_patches" VISGRAD_DELIMITER_AT)
if(NOT VISGRAD_DELIMITER_AT EQUAL -1)
  message(FATAL_ERROR "${VISGRAD_TEAPOT_DATA} contains the raw string delimiter of teapot_patches.cpp.in")
endif()
configure_file(src/scene/teapot_patches.cpp.in ${CMAKE_BINARY_DIR}/generated/teapot_patches.cpp @ONLY)
add_library(visgrad_core STATIC ${VISGRAD_CORE_SOURCES} ${CMAKE_BINARY_DIR}/generated/teapot_patches.cpp)
target_include_directories(visgrad_core PUBLIC src)
set_target_properties(visgrad_core PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module
target_compile_options(visgrad_core PUBLIC -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(visgrad_core PUBLIC
  embree OpenMeshCore CGAL::CGAL OpenEXR::OpenEXR Ceres::ceres Eigen3::Eigen TBB::tbb
  nlohmann_json::nlohmann_json PNG::PNG Boost::headers)

file(GLOB VISGRAD_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(visgrad ${VISGRAD_CLI_SOURCES})
target_link_libraries(visgrad PRIVATE visgrad_core CLI11::CLI11)
# meta.json of experiments records the commit of this source tree.
target_compile_definitions(visgrad PRIVATE VISGRAD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

enable_testing()
file(GLOB VISGRAD_TEST_SOURCES CONFIGURE_DEPENDS tests/*.cpp)
add_executable(visgrad_tests ${VISGRAD_TEST_SOURCES})
target_link_libraries(visgrad_tests PRIVATE visgrad_core GTest::gtest GTest::gtest_main)
target_compile_definitions(visgrad_tests PRIVATE
  VISGRAD_BIN="$<TARGET_FILE:visgrad>"
  VISGRAD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(visgrad_tests visgrad)
include(GoogleTest)
# Two labels: `ctest -L fast` (well under two minutes on 2 cores) and `slow` (the statistical checks against
# fd references and the experiment runs, each over 5 s). A new test is fast unless it is named here.
set(VISGRAD_SLOW_TESTS
  Experiment.EveryShippedSpecRunsQuick
  ReparamIntegration.MeetsTheBarOnShadowJsonWithTheEmitterConvolution
  ReparamIntegration.MeetsTheBarOnTheFig3ScenesAt512Spp
  ReparamIntegration.ShadowOnly
  ReparamIntegration.PrimarySilhouettesOfASharpObject
  ReparamIntegration.ControlVariatesReduceVariance
  ReparamIntegration.ScaleOfAnObjectAndItsShadow
  ReparamIntegration.EmitterConvolutionAndItsSearchRaysRemoveTheWideLightsBias
  PixelFilters.EveryEstimatorAgainstFdUnderEachFilter
  EdgeSampling.SharpObjectAndShadowSceneMatchFd
  EdgeSampling.PrimaryTermMatchesFdWhereNaiveFails
  EdgeSampling.ShadowOnlySceneMatchesFd
  EdgeSampling.SecondaryErrorFallsWithMoreSamples
  EdgeSampling.ErrorFallsWithMoreSamples
  EdgeSampling.SplitNormalCreaseOfACylinderMatchesFd
  EdgeMovingLight.UniformSphereLightMatchesFd
  ReparamOutline.EmitterEdgesMatchFdAcrossTheFilterSupportAndAlongThemselves
  ReparamOutline.PlateEdgesMatchFdAcrossAndAlongThemselves
  ReparamLightSearch.SmallSphereLightPenumbraIsRecovered
  Multiview.StarfishShapeNeedsTheBoundaryTermAndEveryEstimatorRecoversTheTexture
  Multiview.AppleShapeFromGlossyReflectionsNeedsTheBoundaryTerm
  Multiview.ReparamRecoversTheShapeNaiveDoesNot
  Hybrid.MatchesFdOnPrimaryAndSecondaryDiscontinuities
  NaiveVsFd.NaiveMissesTheBoundaryTermOfTheShadow
  NaiveVsFd.AgreeForContinuousParameters
  Robustness.MutatedScenesExitCleanly
  SamplingBsdf.BeckmannDielectricMatchesPdf
  Regression.EstimatorsStayWithinTheirRecordedError)
list(JOIN VISGRAD_SLOW_TESTS ":" VISGRAD_SLOW_FILTER)
gtest_discover_tests(visgrad_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60
                     TEST_FILTER "-${VISGRAD_SLOW_FILTER}" PROPERTIES LABELS fast)
gtest_discover_tests(visgrad_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60
                     TEST_FILTER "${VISGRAD_SLOW_FILTER}" PROPERTIES LABELS slow)

file(GLOB VISGRAD_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
add_executable(visgrad_bench ${VISGRAD_BENCH_SOURCES})
target_link_libraries(visgrad_bench PRIVATE visgrad_core benchmark::benchmark)
target_compile_definitions(visgrad_bench PRIVATE VISGRAD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

if(VISGRAD_FUZZ)
  add_executable(visgrad_scene_loader_fuzz fuzz/scene_loader_fuzz.cpp)
  target_link_libraries(visgrad_scene_loader_fuzz PRIVATE visgrad_core)
  target_link_options(visgrad_scene_loader_fuzz PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(visgrad_scene_loader_fuzz PRIVATE VISGRAD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_executable(visgrad_mesh_reader_fuzz fuzz/mesh_reader_fuzz.cpp)
  target_link_libraries(visgrad_mesh_reader_fuzz PRIVATE visgrad_core)
  target_link_options(visgrad_mesh_reader_fuzz PRIVATE -fsanitize=fuzzer)
endif()

# The Python module (src/python): visgrad.cpython-*.so in the build tree; tests/python runs it with pytest.
# The interpreter is Debian's (python3-numpy, python3-pytest), unless -DPython_EXECUTABLE says otherwise.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(visgrad_python NO_EXTRAS src/python/visgrad_module.cpp src/python/adjoint_functions.cpp)
set_target_properties(visgrad_python PROPERTIES OUTPUT_NAME visgrad)
target_link_libraries(visgrad_python PRIVATE visgrad_core)
# `cmake --install build` puts it where Debian's python3 looks under the prefix (/usr/local by default).
set(VISGRAD_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "where cmake --install puts the Python module, relative to the prefix")
install(TARGETS visgrad_python LIBRARY DESTINATION ${VISGRAD_PYTHON_INSTALL_DIR})
install(TARGETS visgrad RUNTIME DESTINATION bin)
add_test(NAME python_tests COMMAND ${Python_EXECUTABLE} -m pytest -q ${CMAKE_SOURCE_DIR}/tests/python)
set_tests_properties(python_tests PROPERTIES ENVIRONMENT "VISGRAD_BUILD=${CMAKE_BINARY_DIR}"
                     WORKING_DIRECTORY ${CMAKE_BINARY_DIR} TIMEOUT 600 LABELS fast)
