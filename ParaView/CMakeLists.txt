# The same module sources, built as a ParaView 5.11 plugin. The server-manager
# XML lives here so the VTK modules build without ParaView. Representation/ is a
# ParaView-only module: the "Tree Tessellation" representation.
paraview_add_plugin(TreeRemodel
  VERSION "${PROJECT_VERSION}"
  MODULES TreeRemodel::Filters TreeRemodel::Rendering TreeRemodel::ParaViewRepresentation
  MODULE_FILES ${treeremodel_module_files}
  SERVER_MANAGER_XML TreeRemodel.xml TreeRemodelRepresentation.xml)
