cmake_minimum_required(VERSION 3.18)
project(yade-concrete LANGUAGES CXX VERSION 0.1)

# ---- the installed YADE: version, folders, and the defines of its ABI (cmake/yade_config.py) -------------
set(YADE_EXECUTABLE "yade-double" CACHE STRING "YADE launcher whose build the plugin joins")
set(YADE_PYTHON "/usr/bin/python3" CACHE FILEPATH "Debian's python3 (the one YADE is built for)")
set(YADE_DROP_DEFINE "" CACHE STRING "Testing only: leave this ABI define out (the ABI check must then fail)")
set(YADE_KNOWN_TAG "2023.02a")
set(YADE_KNOWN_COMMIT "d081c80d051b7a4aa60e2ffaa18353e1a9a9fa60")

execute_process(COMMAND ${YADE_PYTHON} ${CMAKE_SOURCE_DIR}/cmake/yade_config.py --cmake --yade ${YADE_EXECUTABLE}
	OUTPUT_VARIABLE _yc ERROR_VARIABLE _yc_err RESULT_VARIABLE _yc_rc)
if(NOT _yc_rc EQUAL 0)
	message(FATAL_ERROR "YADE not found: ${_yc_err}\nFix: run `bash scripts/setup.sh` (or apt-get install yade python3-yade).")
endif()
string(REPLACE "\n" ";" _yc_lines "${_yc}")
foreach(_l IN LISTS _yc_lines)
	if(_l MATCHES "^([A-Za-z]+)=(.*)$")
		string(REPLACE "," ";" YADE_${CMAKE_MATCH_1} "${CMAKE_MATCH_2}")
	endif()
endforeach()
message(STATUS "YADE ${YADE_version} at ${YADE_libDir}")
message(STATUS "YADE ABI defines (from yade.config.features): ${YADE_defines}")
if(NOT YADE_version STREQUAL YADE_KNOWN_TAG)
	message(FATAL_ERROR "installed YADE is ${YADE_version}; this plugin is built and tested against ${YADE_KNOWN_TAG} "
		"(headers at commit ${YADE_KNOWN_COMMIT}). Install Debian 12's yade 2023.02a, or port the plugin.")
endif()
if(YADE_DROP_DEFINE)
	list(REMOVE_ITEM YADE_defines ${YADE_DROP_DEFINE})
	message(WARNING "YADE_DROP_DEFINE: ${YADE_DROP_DEFINE} left out on purpose: this build must fail the ABI check")
endif()

# ---- YADE's headers: from the cache outside the repository (cmake/yade_headers.sh) -------------------------
if(NOT YADE_HEADERS OR NOT EXISTS "${YADE_HEADERS}/.yade-concrete-source")
	execute_process(COMMAND bash ${CMAKE_SOURCE_DIR}/cmake/yade_headers.sh ${YADE_KNOWN_TAG} ${YADE_KNOWN_COMMIT}
		OUTPUT_VARIABLE _yh OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _yh_rc)
	if(NOT _yh_rc EQUAL 0)
		message(FATAL_ERROR "YADE headers missing (see the message above). Set YADE_GIT or YADE_SOURCE_DIR and configure again.")
	endif()
	set(YADE_HEADERS "${_yh}" CACHE PATH "YADE ${YADE_KNOWN_TAG} headers (cache outside the repository)" FORCE)
endif()
file(STRINGS "${YADE_HEADERS}/.yade-concrete-source" _stamp LIMIT_COUNT 1)
if(NOT _stamp STREQUAL YADE_KNOWN_COMMIT)
	message(FATAL_ERROR "headers in ${YADE_HEADERS} are from commit ${_stamp}, not ${YADE_KNOWN_TAG} (${YADE_KNOWN_COMMIT}): "
		"remove that folder and configure again")
endif()

# ---- the plugin -------------------------------------------------------------------------------------------
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
	set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
find_package(Eigen3 REQUIRED NO_MODULE)
set(Python3_EXECUTABLE ${YADE_PYTHON})
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(OpenMP REQUIRED)
find_package(Boost REQUIRED)

add_library(yade_concrete SHARED pkg/Concrete.cpp pkg/AbiCheck.cpp)
target_include_directories(yade_concrete SYSTEM PRIVATE ${YADE_HEADERS} ${Python3_INCLUDE_DIRS} ${MPI_CXX_INCLUDE_DIRS} ${Boost_INCLUDE_DIRS})
target_include_directories(yade_concrete PRIVATE ${CMAKE_SOURCE_DIR}/pkg)
target_compile_definitions(yade_concrete PRIVATE ${YADE_defines} YADE_CONCRETE_HEADERS_TAG="${YADE_KNOWN_TAG}")
# (the two BOOST_ defines only silence deprecation notes of headers YADE includes; they change no layout)
target_compile_definitions(yade_concrete PRIVATE BOOST_BIND_GLOBAL_PLACEHOLDERS BOOST_ALLOW_DEPRECATED_HEADERS)
target_compile_options(yade_concrete PRIVATE ${YADE_flags} -Wall)
target_link_libraries(yade_concrete PRIVATE Eigen3::Eigen OpenMP::OpenMP_CXX
	${YADE_libDir}/libyade.so ${YADE_libDir}/libpkg_dem.so ${YADE_libDir}/libpkg_common.so)
set_target_properties(yade_concrete PROPERTIES BUILD_RPATH "${YADE_libDir}" INSTALL_RPATH "${YADE_libDir}")

# ---- overlay prefix + launcher: yade loads the plugin without installing -----------------------------------
file(RELATIVE_PATH YADE_libRel "/usr" "${YADE_libDir}")
set(YADE_OVERLAY "${CMAKE_BINARY_DIR}/overlay")
add_custom_command(TARGET yade_concrete POST_BUILD
	COMMAND bash ${CMAKE_SOURCE_DIR}/cmake/make_overlay.sh ${YADE_libDir} ${YADE_OVERLAY}/${YADE_libRel} $<TARGET_FILE:yade_concrete>
	COMMENT "overlay of YADE's libraries + the plugin in ${YADE_OVERLAY}")
configure_file(cmake/launcher.in ${CMAKE_BINARY_DIR}/yade-concrete @ONLY
	FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
file(WRITE ${CMAKE_BINARY_DIR}/yade-concrete.env
	"YADE_PREFIX=${YADE_OVERLAY}\nYADE_PY_DIR=${YADE_pyDir}\nYADE_CONCRETE_PY=${CMAKE_SOURCE_DIR}/py\nYADE_EXECUTABLE=${YADE_executable}\n")

# ABI probe for the tests: AbiCheck.cpp alone, compiled with one define left out, in an overlay of its own;
# yade_concrete.abi.check() must catch it. (EIGEN_DONT_ALIGN alone changes no layout while EIGEN_DONT_VECTORIZE
# stays: measured, the probe's sizes and offsets were identical; YADE_MPI moves Scene's members.)
option(YADE_CONCRETE_ABI_PROBE "build the wrong-ABI probe the tests use" ON)
set(YADE_CONCRETE_ABI_PROBE_DROP "YADE_MPI" CACHE STRING "defines the ABI probe leaves out")
if(YADE_CONCRETE_ABI_PROBE)
	set(_probe_defines ${YADE_defines})
	list(REMOVE_ITEM _probe_defines ${YADE_CONCRETE_ABI_PROBE_DROP})
	add_library(yade_concrete_abiprobe SHARED pkg/AbiCheck.cpp)
	target_include_directories(yade_concrete_abiprobe SYSTEM PRIVATE ${YADE_HEADERS} ${Python3_INCLUDE_DIRS} ${MPI_CXX_INCLUDE_DIRS} ${Boost_INCLUDE_DIRS})
	target_compile_definitions(yade_concrete_abiprobe PRIVATE ${_probe_defines} YADE_CONCRETE_HEADERS_TAG="${YADE_KNOWN_TAG}")
	target_compile_definitions(yade_concrete_abiprobe PRIVATE BOOST_BIND_GLOBAL_PLACEHOLDERS BOOST_ALLOW_DEPRECATED_HEADERS)
	target_compile_options(yade_concrete_abiprobe PRIVATE ${YADE_flags})
	target_link_libraries(yade_concrete_abiprobe PRIVATE Eigen3::Eigen OpenMP::OpenMP_CXX ${YADE_libDir}/libyade.so)
	set_target_properties(yade_concrete_abiprobe PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/abiprobe BUILD_RPATH "${YADE_libDir}")
	add_custom_command(TARGET yade_concrete_abiprobe POST_BUILD
		COMMAND bash ${CMAKE_SOURCE_DIR}/cmake/make_overlay.sh ${YADE_libDir} ${CMAKE_BINARY_DIR}/overlay-abiprobe/${YADE_libRel} $<TARGET_FILE:yade_concrete_abiprobe>)
	file(APPEND ${CMAKE_BINARY_DIR}/yade-concrete.env "YADE_ABIPROBE_PREFIX=${CMAKE_BINARY_DIR}/overlay-abiprobe\nYADE_ABIPROBE_DROP=${YADE_CONCRETE_ABI_PROBE_DROP}\n")
endif()

install(TARGETS yade_concrete LIBRARY DESTINATION ${YADE_libDir})

# ---- benchmarks: what two OpenMP threads give on this machine without YADE (scripts/bench_law.py --ceiling) --------
add_executable(omp_ceiling bench/omp_ceiling.cpp)
target_link_libraries(omp_ceiling PRIVATE OpenMP::OpenMP_CXX)

# ---- tests ------------------------------------------------------------------------------------------------
enable_testing()
find_package(GTest)
if(GTest_FOUND)
	add_executable(test_concrete_law tests/cpp/test_concrete_law.cpp)
	target_include_directories(test_concrete_law PRIVATE ${CMAKE_SOURCE_DIR}/pkg)
	target_link_libraries(test_concrete_law PRIVATE GTest::gtest_main Eigen3::Eigen)
	add_test(NAME cpp_unit COMMAND test_concrete_law)
else()
	message(WARNING "GoogleTest not found (apt-get install libgtest-dev): C++ unit tests skipped")
endif()
add_test(NAME pytest COMMAND env YADE_CONCRETE_BUILD=${CMAKE_BINARY_DIR} ${YADE_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/py
	WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(pytest PROPERTIES TIMEOUT 2700)
