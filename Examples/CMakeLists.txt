add_subdirectory(tree-remodel)
