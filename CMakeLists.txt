cmake_minimum_required(VERSION 3.18)
project(osom LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(OSOM_SANITIZE "build with -fsanitize=address,undefined" OFF)
option(OSOM_C_TESTS "build the C unit tests" OFF)
option(OSOM_SIMD_CLONES "AVX2 clones of the hot loops beside the baseline x86-64 code (csrc/base/simd.h)" ON)

# SUNDIALS: link the few libraries osom needs directly (Debian's CMake config
# also declares MPI, PETSc and hypre targets that we do not want).
find_path(SUNDIALS_INCLUDE_DIR cvodes/cvodes.h)
find_library(SUNDIALS_CVODES sundials_cvodes)
find_library(SUNDIALS_ARKODE sundials_arkode)
find_library(SUNDIALS_NVECSERIAL sundials_nvecserial)
find_library(SUNDIALS_SUNMATDENSE sundials_sunmatrixdense)
find_library(SUNDIALS_SUNLSDENSE sundials_sunlinsoldense)
find_library(SUNDIALS_CORE sundials_core)   # SUNDIALS >= 7 only
foreach(v SUNDIALS_INCLUDE_DIR SUNDIALS_CVODES SUNDIALS_ARKODE SUNDIALS_NVECSERIAL SUNDIALS_SUNMATDENSE SUNDIALS_SUNLSDENSE)
  if(NOT ${v})
    message(FATAL_ERROR
      "\nosom needs SUNDIALS (CVODES, ARKODE) and could not find ${v}.\n"
      "Install it first:  apt-get install libsundials-dev   (Debian/Ubuntu)\n"
      "                   or set CMAKE_PREFIX_PATH to a SUNDIALS 6.4+/7.x install.\n")
  endif()
endforeach()
# A SUNDIALS >= 7 built with MPI includes <mpi.h> from sundials_types.h.
file(STRINGS "${SUNDIALS_INCLUDE_DIR}/sundials/sundials_config.h" _sun_major REGEX "define SUNDIALS_VERSION_MAJOR")
file(STRINGS "${SUNDIALS_INCLUDE_DIR}/sundials/sundials_config.h" _sun_mpi REGEX "define SUNDIALS_MPI_ENABLED 1")
string(REGEX MATCH "[0-9]+" _sun_major "${_sun_major}")
set(OSOM_SUNDIALS_MPI_INCLUDES "")
if(_sun_major GREATER_EQUAL 7 AND _sun_mpi)
  find_package(MPI COMPONENTS C REQUIRED)
  set(OSOM_SUNDIALS_MPI_INCLUDES ${MPI_C_INCLUDE_DIRS})
endif()
message(STATUS "osom: SUNDIALS ${_sun_major}.x in ${SUNDIALS_INCLUDE_DIR}")
set(SUNDIALS_LIBS ${SUNDIALS_CVODES} ${SUNDIALS_ARKODE} ${SUNDIALS_SUNLSDENSE} ${SUNDIALS_SUNMATDENSE} ${SUNDIALS_NVECSERIAL})
if(SUNDIALS_CORE)
  list(APPEND SUNDIALS_LIBS ${SUNDIALS_CORE})
endif()
# Optional: SUNDIALS' KLU interface (SuiteSparse) for the sparse Newton matrix.
# Without it every model uses the dense solver and jacobian='sparse' is refused.
find_library(SUNDIALS_SUNLSKLU sundials_sunlinsolklu)
find_library(SUNDIALS_SUNMATSPARSE sundials_sunmatrixsparse)
find_library(OSOM_KLU_LIB klu)
find_path(OSOM_KLU_INCLUDE klu.h PATH_SUFFIXES suitesparse)
set(OSOM_KLU_DEFS "")
set(OSOM_KLU_INCLUDES "")
if(SUNDIALS_SUNLSKLU AND SUNDIALS_SUNMATSPARSE AND OSOM_KLU_LIB AND OSOM_KLU_INCLUDE)
  message(STATUS "osom: sparse Newton matrix with KLU (${OSOM_KLU_LIB})")
  list(PREPEND SUNDIALS_LIBS ${SUNDIALS_SUNLSKLU} ${SUNDIALS_SUNMATSPARSE})
  list(APPEND SUNDIALS_LIBS ${OSOM_KLU_LIB})
  set(OSOM_KLU_DEFS OSOM_HAVE_KLU)
  set(OSOM_KLU_INCLUDES ${OSOM_KLU_INCLUDE})
else()
  message(STATUS "osom: no KLU (libsuitesparse-dev), the Newton matrix is always dense")
endif()

# The C sources by layer, bottom to top (docs/ARCHITECTURE.md, "Layers"; each
# folder includes and calls only its own and lower folders, tests/test_layout.py):
# base (component interface, shared laws, fast maths, meshes), hydraulics and
# marine (independent of each other), crane, core (assembly, integrators,
# SUNDIALS kernels), export (scene, VTF, ParaView); python (the extension) on top.
set(OSOM_CORE_LAYERS base hydraulics marine crane core export)
set(OSOM_CORE_SOURCES "")
foreach(layer ${OSOM_CORE_LAYERS})
  file(GLOB _layer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/csrc/${layer}/*.c)
  list(APPEND OSOM_CORE_SOURCES ${_layer_sources})
endforeach()
# the extension, and the C timing loop that benchmarks/bench_crane.py calls through it
file(GLOB OSOM_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/csrc/python/*.c)
list(APPEND OSOM_PYTHON_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/bench_mass_matrix.c)

set(OSOM_WARN -Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)
set(OSOM_SAN_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)

add_library(osom_core STATIC ${OSOM_CORE_SOURCES})
# a seed gives the same sea everywhere: no fused multiply-add in the wave code;
# nor in sunfast.c, whose kernels must round as SUNDIALS' own do; nor in
# fastmath.c, whose exponential and sine must give the same bits everywhere;
# nor in vessel_type.c, the wave loads' sums; nor in splu.c; nor in live.c, whose
# sea blend a replay repeats in NumPy bit for bit.  (Their AVX2
# clones, csrc/base/simd.h, must round as their baseline versions.)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(csrc/marine/waves.c csrc/marine/rng.c csrc/core/sunfast.c csrc/base/fastmath.c
                              csrc/marine/vessel_type.c csrc/core/splu.c csrc/core/live.c
                              PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
target_include_directories(osom_core PUBLIC ${SUNDIALS_INCLUDE_DIR} ${OSOM_SUNDIALS_MPI_INCLUDES} ${OSOM_KLU_INCLUDES} ${CMAKE_CURRENT_SOURCE_DIR}/csrc)
target_compile_definitions(osom_core PRIVATE ${OSOM_KLU_DEFS})
if(NOT OSOM_SIMD_CLONES)
  target_compile_definitions(osom_core PRIVATE OSOM_NO_SIMD_CLONES)
endif()
target_compile_options(osom_core PRIVATE ${OSOM_WARN})
set_target_properties(osom_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
find_package(Threads REQUIRED)
target_link_libraries(osom_core PUBLIC ${SUNDIALS_LIBS} m Threads::Threads)
if(OSOM_SANITIZE)
  target_compile_options(osom_core PUBLIC ${OSOM_SAN_FLAGS} -O1 -g)
  target_link_options(osom_core PUBLIC -fsanitize=address,undefined)
endif()

if(OSOM_C_TESTS)
  add_executable(test_core csrc/tests/test_core.c)
  target_compile_options(test_core PRIVATE ${OSOM_WARN})
  find_package(Threads REQUIRED)
  target_link_libraries(test_core osom_core Threads::Threads)
  add_executable(test_vessel csrc/tests/test_vessel.c)
  target_compile_options(test_vessel PRIVATE ${OSOM_WARN})
  target_link_libraries(test_vessel osom_core Threads::Threads)
  add_executable(test_dp csrc/tests/test_dp.c)
  target_compile_options(test_dp PRIVATE ${OSOM_WARN})
  target_link_libraries(test_dp osom_core Threads::Threads)
  foreach(t test_hydraulics test_waves test_crane test_wire test_geometry test_sunfast test_splu test_fastmath)
    add_executable(${t} csrc/tests/${t}.c)
    target_compile_options(${t} PRIVATE ${OSOM_WARN})
    target_link_libraries(${t} osom_core Threads::Threads)
  endforeach()
  # the STL reader over a corpus of mutated files (tests/stl_corpus.py), run by .ci/asan.sh
  add_executable(stl_fuzz csrc/tests/stl_fuzz.c)
  target_compile_options(stl_fuzz PRIVATE ${OSOM_WARN})
  target_link_libraries(stl_fuzz osom_core Threads::Threads)
  # test_sunfast checks the sparse kernels only where they are built
  target_compile_definitions(test_sunfast PRIVATE ${OSOM_KLU_DEFS})
  target_compile_definitions(test_splu PRIVATE ${OSOM_KLU_DEFS})
endif()

if(SKBUILD OR OSOM_PYTHON)
  find_package(Python COMPONENTS Interpreter Development.Module NumPy REQUIRED)
  Python_add_library(_core MODULE ${OSOM_PYTHON_SOURCES} WITH_SOABI)
  target_link_libraries(_core PRIVATE osom_core Python::NumPy)
  target_compile_options(_core PRIVATE ${OSOM_WARN})
  install(TARGETS _core DESTINATION osom)
endif()

# the FMU's generic library (osom.fmu): csrc/fmu/fmu.cmake
if(SKBUILD OR OSOM_PYTHON OR OSOM_FMU)
  include(${CMAKE_CURRENT_SOURCE_DIR}/csrc/fmu/fmu.cmake)
endif()
