# Google Benchmark programs, one per folder; built into build/bin as bench_<library>.
foreach(folder calib scenarios cage sensors runner)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()
