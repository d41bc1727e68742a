# iwpgpe::iwpgpe — the heap-free learner core. Depends on Eigen only.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
add_library(iwpgpe STATIC
  src/instantiations.cpp src/control/instantiations.cpp src/control/c_abi.cpp)
add_library(iwpgpe::iwpgpe ALIAS iwpgpe)
iwpgpe_embedded_target(iwpgpe)
target_include_directories(iwpgpe PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(iwpgpe PUBLIC Eigen3::Eigen)
# Every translation unit that sees an iwpgpe type must agree on Eigen's
# layout: no static over-alignment (objects may live in any caller-provided
# static storage, C ABI included) and no fused multiply-add contraction, so
# host and Cortex-M draw and update bit-for-bit alike where libm agrees.
target_compile_definitions(iwpgpe PUBLIC EIGEN_MAX_STATIC_ALIGN_BYTES=0)
target_compile_options(iwpgpe PUBLIC -ffp-contract=off)
set_target_properties(iwpgpe PROPERTIES EXPORT_NAME iwpgpe)

install(TARGETS iwpgpe EXPORT iwpgpeTargets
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
