if(TARGET relief_cli)
  add_test(NAME cli_contract COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:relief_cli>)
  set_tests_properties(cli_contract PROPERTIES TIMEOUT 300)
endif()
