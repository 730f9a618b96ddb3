file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(bench_srcs)
  add_executable(tvsim_bench ${bench_srcs})
  target_link_libraries(tvsim_bench PRIVATE tvsim_app benchmark::benchmark tvsim::bullet tvsim_warnings)
  target_compile_definitions(tvsim_bench PRIVATE TVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # reader_bench's files
  find_package(mujoco CONFIG QUIET)
  if(mujoco_FOUND)
    target_link_libraries(tvsim_bench PRIVATE mujoco::mujoco)
    target_compile_definitions(tvsim_bench PRIVATE TVSIM_HAVE_MUJOCO=1)
  endif()
endif()

# The physics benchmark: a plain command that prints its figures (see its header).
add_executable(tvsim_physics_bench physics/physics_bench.cc)
target_link_libraries(tvsim_physics_bench PRIVATE tvsim_app tvsim::bullet tvsim_warnings fmt::fmt)
find_package(mujoco CONFIG QUIET)
target_include_directories(tvsim_physics_bench PRIVATE ${PROJECT_SOURCE_DIR})  # engine/import, engine/physics headers
if(mujoco_FOUND)
  target_link_libraries(tvsim_physics_bench PRIVATE mujoco::mujoco tinyxml2::tinyxml2)
  target_compile_definitions(tvsim_physics_bench PRIVATE TVSIM_HAVE_MUJOCO=1)
endif()

# The contact benchmark: the particle pour in tvsim, raw Bullet and MuJoCo (see its header).
add_executable(tvsim_contact_bench contact/contact_bench.cc)
target_link_libraries(tvsim_contact_bench PRIVATE tvsim_app tvsim::bullet tvsim_warnings)
target_compile_definitions(tvsim_contact_bench PRIVATE TVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(mujoco_FOUND)
  target_link_libraries(tvsim_contact_bench PRIVATE mujoco::mujoco)
  target_compile_definitions(tvsim_contact_bench PRIVATE TVSIM_HAVE_MUJOCO=1)
endif()
