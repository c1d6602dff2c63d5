set(classes
  vtkXfrogReader
  vtkSkeletonExtractor)

vtk_module_add_module(TreeRemodel::Filters
  CLASSES ${classes})
vtk_module_link(TreeRemodel::Filters PRIVATE TreeRemodelCore)
