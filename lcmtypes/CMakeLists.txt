# LCM message types: every handarm_*.lcm becomes a C++ header (include "handarm/<type>.hpp") and,
# with a JDK, a class in build/share/java/handarm_lcmtypes.jar for lcm-spy and lcm-logplayer-gui.
file(GLOB HANDARM_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/handarm_*.lcm)

set(generated_cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(generated_headers)
foreach(lcm_file ${HANDARM_LCM_FILES})
  get_filename_component(type_name ${lcm_file} NAME_WE)
  string(REGEX REPLACE "^handarm_" "" type_name ${type_name})
  list(APPEND generated_headers ${generated_cpp_dir}/handarm/${type_name}.hpp)
endforeach()

add_custom_command(
  OUTPUT ${generated_headers}
  COMMAND ${LCM_GEN} --cpp --cpp-hpath ${generated_cpp_dir} ${HANDARM_LCM_FILES}
  DEPENDS ${HANDARM_LCM_FILES}
  COMMENT "lcm-gen --cpp: handarm message types"
  VERBATIM)
add_custom_target(handarm_lcmtypes_cpp DEPENDS ${generated_headers})

# Header-only: the generated code needs lcm_coretypes.h but not liblcm. SYSTEM keeps lcm-gen's code
# out of our warnings.
add_library(handarm_lcmtypes INTERFACE)
add_dependencies(handarm_lcmtypes handarm_lcmtypes_cpp)
target_include_directories(handarm_lcmtypes SYSTEM INTERFACE ${generated_cpp_dir} ${LCM_INCLUDE_DIR})

find_package(Java 1.8 COMPONENTS Development QUIET)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
if(Java_JAVAC_EXECUTABLE AND Java_JAR_EXECUTABLE AND LCM_JAR)
  set(java_source_dir ${CMAKE_CURRENT_BINARY_DIR}/java-src)
  set(java_class_dir ${CMAKE_CURRENT_BINARY_DIR}/java-classes)
  set(handarm_jar ${CMAKE_BINARY_DIR}/share/java/handarm_lcmtypes.jar)
  # The class list is not known before lcm-gen runs, so one command generates, compiles and packs.
  add_custom_command(
    OUTPUT ${handarm_jar}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${java_source_dir} ${java_class_dir}
    COMMAND ${LCM_GEN} --java --jpath ${java_source_dir} ${HANDARM_LCM_FILES}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${java_class_dir} ${CMAKE_BINARY_DIR}/share/java
    COMMAND ${CMAKE_COMMAND} -DJAVAC=${Java_JAVAC_EXECUTABLE} -DLCM_JAR=${LCM_JAR}
            -DSOURCE_DIR=${java_source_dir} -DCLASS_DIR=${java_class_dir}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_java.cmake
    COMMAND ${Java_JAR_EXECUTABLE} cf ${handarm_jar} -C ${java_class_dir} .
    DEPENDS ${HANDARM_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/compile_java.cmake
    COMMENT "lcm-gen --java + javac: ${handarm_jar}"
    VERBATIM)
  add_custom_target(handarm_lcmtypes_java ALL DEPENDS ${handarm_jar})
  set(HANDARM_LCMTYPES_JAR ${handarm_jar} PARENT_SCOPE)
  set(HANDARM_JAR_TOOL ${Java_JAR_EXECUTABLE} PARENT_SCOPE)
else()
  message(STATUS "handarm: no JDK or /usr/share/java/lcm.jar (liblcm-java): skipping handarm_lcmtypes.jar")
endif()
