add_subdirectory(tree-remodel)
add_subdirectory(tree-viewer)
