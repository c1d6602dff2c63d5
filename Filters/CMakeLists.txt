set(classes
  vtkBranchWrapper
  vtkSkeletonExtractor
  vtkSkinDeformer
  vtkSkinWeighter
  vtkTreeRefinement
  vtkTreeRemodeler
  vtkWindAnimator
  vtkXfrogReader)

vtk_module_add_module(TreeRemodel::Filters
  CLASSES ${classes}
  SOURCES SkeletonArrays.cxx
  PRIVATE_HEADERS SkeletonArrays.h)
vtk_module_link(TreeRemodel::Filters PRIVATE TreeRemodelCore)
