# The coordinator, one library per role (docs/design.md "Folders and include
# rules"). Link edges, which tests/tools/include_rules.py checks against the
# #include lines:
#   nn, files, ga  -> common
#   adversary      -> nn, files, common
#   cluster        -> common, worker (the in-process evaluator flies flights)
#   run            -> adversary, ga, cluster (its evaluator seam only), files, worker, common
#   app            -> everything above
add_subdirectory(nn)
add_subdirectory(files)
add_subdirectory(ga)
add_subdirectory(adversary)
add_subdirectory(cluster)
add_subdirectory(run)
add_subdirectory(app)
