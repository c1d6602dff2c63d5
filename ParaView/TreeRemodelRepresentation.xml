<ServerManagerConfiguration>
  <ProxyGroup name="representations">
    <!-- Surface with vtkTreeTessellationMapper as its mapper (vtkTreeForestMapper for a
         forest); the leaves of a leaf block by a second actor (vtkTreeLeafMapper). -->
    <RepresentationProxy name="TreeTessellationRepresentation"
                         class="vtkTreeTessellationRepresentation"
                         processes="client|renderserver|dataserver"
                         base_proxygroup="representations"
                         base_proxyname="SurfaceRepresentation">
      <Documentation short_help="Draws a remodelled tree refined by the GPU.">
        The Surface representation drawn with vtkTreeTessellationMapper: tessellation
        shaders refine, round and displace the low-poly tree mesh of Tree Remodel, Tree
        Skin Weights or Tree Wind (Reynolds et al. 2011, section 3.3). A forest (the Tree
        Forest Reader's trees) is drawn by vtkTreeForestMapper, each tree at its placement
        with its own level of detail.
      </Documentation>
      <IntVectorProperty name="Tessellation" command="SetTessellation"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>Tessellate (on) or draw the base mesh (off).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="MaxTessellationLevel" command="SetMaxTessellationLevel"
                            number_of_elements="1" default_values="16">
        <DoubleRangeDomain name="range" min="1" max="64" />
        <Documentation>The largest level a face can get (Expression 2).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MaxTessellationDistance" command="SetMaxTessellationDistance"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Distance at which Expression 2 falls to zero; 0: 3 bounds diagonals.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="TessellationStartDistance"
                            command="SetTessellationStartDistance"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Faces farther than this stay unrefined; 0: MaxTessellationDistance.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="LevelFalloff" command="SetLevelFalloff"
                            number_of_elements="1" default_values="0.5">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>Branch level L weighs LevelFalloff^L: the trunk and limbs refine first.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="DisplacementScale" command="SetDisplacementScale"
                            number_of_elements="1" default_values="0.15">
        <Documentation>Bark relief, times the branch's root radius; 0: none.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="LevelCullDistances" command="SetLevelCullDistance"
                            clean_command="RemoveAllLevelCullDistances" repeat_command="1"
                            number_of_elements_per_command="2" number_of_elements="0">
        <Documentation>Pairs (level, distance): faces of that branch level farther than the
          distance (world units) from the eye are dropped, and the leaves on them; for a
          forest, instance by instance. None by default.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="ForestPerInstanceStatistics"
                         command="SetForestPerInstanceStatistics"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Forests: draw each tree on its own so that LastStatistics reports its
          primitives (slower; for tests and diagnostics).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Leaves" command="SetLeaves"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>Draw the leaves: the input's leaf block (Tree Remodel's Leaves output
          grouped with its Mesh by Group Datasets; for a forest, each output through Convert
          To MultiBlock first), skinned by their bone poses, with a built-in alpha-tested leaf
          texture.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="LeafThinningStartDistance"
                            command="SetLeafThinningStartDistance"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Beyond this distance the leaves become fewer, larger cards that keep
          the crown's covered area; 0: no thinning.</Documentation>
      </DoubleVectorProperty>
      <IdTypeVectorProperty name="LastDrawnLeaves" command="GetLastDrawnLeaves"
                            information_only="1" number_of_elements="1" default_values="0">
        <SimpleIdTypeInformationHelper />
        <Documentation>Leaves drawn by the last render (after thinning).</Documentation>
      </IdTypeVectorProperty>
      <StringVectorProperty name="LastStatistics" command="GetLastStatistics"
                            information_only="1">
        <SimpleStringInformationHelper />
        <Documentation>The last draw as JSON: its path (standard, tree or forest) and, for a
          forest, the primitives and leaves per source tree and per instance.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="LastDrawTessellated" command="GetLastDrawTessellated"
                         information_only="1" number_of_elements="1" default_values="0">
        <SimpleIntInformationHelper />
        <Documentation>Whether the last draw went through the tessellation stages.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="LastDrawPosed" command="GetLastDrawPosed"
                         information_only="1" number_of_elements="1" default_values="0">
        <SimpleIntInformationHelper />
        <Documentation>Whether the last draw was skinned with bone poses (Tree Wind).</Documentation>
      </IntVectorProperty>
      <IdTypeVectorProperty name="LastPrimitivesGenerated" command="GetLastPrimitivesGenerated"
                            information_only="1" number_of_elements="1" default_values="-1">
        <SimpleIdTypeInformationHelper />
        <Documentation>Triangles generated by the last draw (GL query); -1 before it.</Documentation>
      </IdTypeVectorProperty>
    </RepresentationProxy>

    <Extension name="GeometryRepresentation">
      <Documentation>Adds "Tree Tessellation" to the representation types.</Documentation>
      <RepresentationType subproxy="TreeTessellationRepresentation" text="Tree Tessellation"
                          subtype="Surface" />
      <SubProxy>
        <Proxy name="TreeTessellationRepresentation" proxygroup="representations"
               proxyname="TreeTessellationRepresentation" />
        <ShareProperties subproxy="SurfaceRepresentation">
          <Exception name="Input" />
          <Exception name="Visibility" />
          <Exception name="Representation" />
        </ShareProperties>
        <ExposedProperties>
          <PropertyGroup label="Tree Tessellation">
            <Property name="Tessellation" />
            <Property name="MaxTessellationLevel" />
            <Property name="MaxTessellationDistance" />
            <Property name="TessellationStartDistance" />
            <Property name="LevelFalloff" />
            <Property name="DisplacementScale" />
            <Property name="LevelCullDistances" />
            <Property name="Leaves" />
            <Property name="LeafThinningStartDistance" />
            <Hints>
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="Representation" value="Tree Tessellation" />
            </Hints>
          </PropertyGroup>
          <Property name="ForestPerInstanceStatistics" panel_visibility="advanced" />
          <Property name="LastStatistics" panel_visibility="never" />
          <Property name="LastDrawTessellated" panel_visibility="never" />
          <Property name="LastDrawPosed" panel_visibility="never" />
          <Property name="LastPrimitivesGenerated" panel_visibility="never" />
          <Property name="LastDrawnLeaves" panel_visibility="never" />
        </ExposedProperties>
      </SubProxy>
    </Extension>
  </ProxyGroup>
</ServerManagerConfiguration>
