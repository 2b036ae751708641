# The deployment files (deploy/systemd, deploy/k8s, deploy/docker) checked
# against each other and against the built services' --help; needs Debian's
# python3-yaml, and systemd-analyze for the unit verification (else skipped).
find_program(RADISH_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(RADISH_SYSTEM_PYTHON)
  foreach(suite SystemdUnitsTest KubernetesManifestsTest DockerImageTest)
    add_test(NAME deploy_files_${suite}
      COMMAND ${RADISH_SYSTEM_PYTHON} -m unittest -v deploy_files_test.${suite}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(deploy_files_${suite} PROPERTIES
      ENVIRONMENT "RADISH_EXTRACTOR_BIN=$<TARGET_FILE:radish-extractor>;RADISH_INDEX_BIN=$<TARGET_FILE:radish-index>;RADISH_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      TIMEOUT 120 LABELS e2e)
  endforeach()
else()
  message(STATUS "no /usr/bin/python3: the deployment file tests are not run")
endif()
