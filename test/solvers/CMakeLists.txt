facetrack_test(solvers_test main.cc deformable_point_cost_test.cc)
target_link_libraries(solvers_test PRIVATE facetrack::solvers)
