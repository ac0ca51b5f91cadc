# Issue 7's seq05 closed loop in the default suite: the office planner's real seq05 route
# (`swath plan sites/seq05`), followed by the unchanged navigation classes in
# navigator_loop_test's Seq05 case (cross-track RMS on whole swaths <= 5 cm, no waypoint skipped).
# Only when the planner is built. About 30 s CPU, 1 min wall on the shared machine.
if(TARGET swath AND TARGET navigator_loop_test)
  add_test(NAME nav_seq05_test
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/nav_seq05_test.sh $<TARGET_FILE:swath>
                   $<TARGET_FILE:navigator_loop_test> ${PROJECT_SOURCE_DIR}/sites/seq05)
  set_tests_properties(nav_seq05_test PROPERTIES LABELS slow TIMEOUT 600
                       WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
endif()
