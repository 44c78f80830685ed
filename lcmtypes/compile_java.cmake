# javac every generated .java file (their names are known only after lcm-gen ran).
file(GLOB_RECURSE java_sources ${SOURCE_DIR}/*.java)
execute_process(
  COMMAND ${JAVAC} --release 8 -nowarn -cp ${LCM_JAR} -d ${CLASS_DIR} ${java_sources}
  RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "javac failed on the generated LCM types (${result})")
endif()
