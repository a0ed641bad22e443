facetrack_test(solvers_test main.cc deformable_point_cost_test.cc eyebrow_cost_test.cc
               point_registration_cost_test.cc robust_residual_test.cc template_cost_test.cc)
target_link_libraries(solvers_test PRIVATE facetrack::solvers)
