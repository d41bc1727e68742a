# lib/ — the heap-free library, one archive per layer; the linker holds the
# layering (tests/core/layering.cmake proves it):
#
#   iwpgpe::core     RNG, Gaussian, ring, learners, status      Eigen only
#   iwpgpe::tasks    the paper's reaching and cart-pole tasks    core
#                    and their controller bindings
#   iwpgpe::control  tick controller, guard, homing, clamps      core (never tasks)
#   iwpgpe::c        the C ABI (iwpgpe_c/iwpgpe.h)               control + tasks + core
#   iwpgpe::c_reaching  the same ABI for reaching only (no cart-pole code,
#                    a 32-trial ring; firmware links it instead of iwpgpe::c)
#   iwpgpe::c_reaching_no_torque  the same without the drive-torque check
#                    (drives without torque sensors: IWPGPE_C_DRIVE_TORQUE=0)
#   iwpgpe::iwpgpe   all four (INTERFACE umbrella)
#
# Headers stay in one tree (include/iwpgpe/{,control/,tasks/,detail/},
# include/iwpgpe_c/); every part's users get it through core.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# iwpgpe_lib_part(<part> SOURCES ... DEPENDS ...): the archive iwpgpe_<part>,
# alias and export name iwpgpe::<part>, built under the embedded rules.
function(iwpgpe_lib_part part)
  cmake_parse_arguments(P "" "" "SOURCES;DEPENDS" ${ARGN})
  add_library(iwpgpe_${part} STATIC ${P_SOURCES})
  add_library(iwpgpe::${part} ALIAS iwpgpe_${part})
  iwpgpe_embedded_target(iwpgpe_${part})
  target_link_libraries(iwpgpe_${part} PUBLIC ${P_DEPENDS})
  set_target_properties(iwpgpe_${part} PROPERTIES EXPORT_NAME ${part})
endfunction()

iwpgpe_lib_part(core SOURCES src/core/instantiations.cpp DEPENDS Eigen3::Eigen)
target_include_directories(iwpgpe_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Every translation unit that sees an iwpgpe type must agree on Eigen's
# layout and arithmetic: no static over-alignment (objects may live in any
# caller-provided static storage, C ABI included), no explicit SIMD and no
# fused multiply-add contraction. Without SIMD every sum runs in index
# order: Eigen's vectorised reductions start at the first 16-byte-aligned
# element, so two learners at addresses 8 bytes apart summed in different
# orders and parted in the last bits (core:unit "a learner's results do not
# depend on its address"). So host, aarch64 and Cortex-M (which has no
# Eigen SIMD anyway) draw and update bit-for-bit alike where libm agrees.
# PUBLIC on core, so every other part and every user inherits them.
target_compile_definitions(iwpgpe_core PUBLIC EIGEN_MAX_STATIC_ALIGN_BYTES=0 EIGEN_DONT_VECTORIZE)
target_compile_options(iwpgpe_core PUBLIC -ffp-contract=off)

iwpgpe_lib_part(tasks SOURCES src/tasks/instantiations.cpp DEPENDS iwpgpe_core)
iwpgpe_lib_part(control SOURCES src/control/instantiations.cpp DEPENDS iwpgpe_core)
iwpgpe_lib_part(c SOURCES src/c/c_abi.cpp src/c/paper_controllers.cpp
  DEPENDS iwpgpe_control iwpgpe_tasks iwpgpe_core)
iwpgpe_lib_part(c_reaching SOURCES src/c/c_abi.cpp DEPENDS iwpgpe_control iwpgpe_tasks iwpgpe_core)
target_compile_definitions(iwpgpe_c_reaching PRIVATE IWPGPE_C_CART_POLE=0)
# The compact ring (iwpgpe.h, IWPGPE_RING_CAPACITY): PUBLIC, so every user
# of this archive compiles iwpgpe.h with the value it was built with.
target_compile_definitions(iwpgpe_c_reaching PUBLIC IWPGPE_RING_CAPACITY=32)
# ... and the same for drives without torque sensors: the drive-torque check
# compiled out (IWPGPE_C_DRIVE_TORQUE=0: iwpgpe_input's torque fields unread).
iwpgpe_lib_part(c_reaching_no_torque SOURCES src/c/c_abi.cpp DEPENDS iwpgpe_control iwpgpe_tasks iwpgpe_core)
target_compile_definitions(iwpgpe_c_reaching_no_torque PRIVATE IWPGPE_C_CART_POLE=0 IWPGPE_C_DRIVE_TORQUE=0)
target_compile_definitions(iwpgpe_c_reaching_no_torque PUBLIC IWPGPE_RING_CAPACITY=32)

add_library(iwpgpe INTERFACE)
add_library(iwpgpe::iwpgpe ALIAS iwpgpe)
target_link_libraries(iwpgpe INTERFACE iwpgpe_core iwpgpe_tasks iwpgpe_control iwpgpe_c)
set_target_properties(iwpgpe PROPERTIES EXPORT_NAME iwpgpe)

install(TARGETS iwpgpe iwpgpe_core iwpgpe_tasks iwpgpe_control iwpgpe_c iwpgpe_c_reaching
  iwpgpe_c_reaching_no_torque EXPORT iwpgpeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/iwpgpe include/iwpgpe_c DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT iwpgpeTargets NAMESPACE iwpgpe::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/iwpgpe)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/iwpgpeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/iwpgpeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/iwpgpe)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/iwpgpeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/iwpgpeConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/iwpgpeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/iwpgpe)
