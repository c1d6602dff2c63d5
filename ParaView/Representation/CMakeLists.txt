# ParaView-only module (plugin build): the "Tree Tessellation" representation.
vtk_module_add_module(TreeRemodel::ParaViewRepresentation
  CLASSES vtkTreeTessellationRepresentation
  SOURCES vtkTreeTessellationBlockMapper.cxx
  PRIVATE_HEADERS vtkTreeTessellationBlockMapper.h)
