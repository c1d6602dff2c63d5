<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="XfrogReader" class="vtkXfrogReader" label="Xfrog Tree Reader">
      <Documentation short_help="Reads an Xfrog OBJ export of a tree."
                     long_help="Reads an Xfrog OBJ export (one group per branch, a row of square cross-sections each) into one polydata of branches with BranchId and Level, plus the leaves on a second output.">
        Output 0 holds the branch faces with cell data BranchId, Level and CrossSection and the
        branch table in field data; output 1 holds leaves tagged with the branch they sit on.
      </Documentation>
      <OutputPort name="Branches" index="0" />
      <OutputPort name="Leaves" index="1" />
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1"
                            animateable="0" panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>The Xfrog OBJ file to read.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="LevelNames" command="SetLevelNames" number_of_elements="1"
                            default_values="">
        <Documentation>Level prefixes root first, comma separated (e.g. Trunk,Branch,Twig).
          Empty: inferred from the file.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="LeafPatterns" command="SetLeafPatterns" number_of_elements="1"
                            default_values="leaf,leaves,needle,flower,blossom,frond,foliage">
        <Documentation>Comma separated, case-insensitive substrings of non-branch group names.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="NumberOfThreads" command="SetNumberOfThreads"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="256" />
        <Documentation>Threads used to parse; 0 uses every core.</Documentation>
      </IntVectorProperty>
      <Hints>
        <ReaderFactory extensions="obj" file_description="Xfrog Tree OBJ" />
      </Hints>
    </SourceProxy>
    <SourceProxy name="TreeForestReader" class="vtkTreeForestReader" label="Tree Forest Reader">
      <Documentation short_help="Reads a forest: a directory, list file or placement table of trees."
                     long_help="One block per tree (a vtkPartitionedDataSetCollection) with ForestTreeId, TreeSourceId, TreeSource and TreePlacement in each tree's field data; copies of one source share its geometry. Under MPI each rank reads its share of the trees.">
        Output 0 holds the trees (Xfrog branches, QSM skeletons or remodelled meshes), output 1
        the leaves, block for block. Trees that fail are listed in FailedTrees (FILE:LINE:
        message) and their blocks left empty; Strict makes any failure an error.
      </Documentation>
      <OutputPort name="Trees" index="0" />
      <OutputPort name="Leaves" index="1" />
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1"
                            animateable="0" panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>The directory, list file or placement table.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="UpAxis" command="SetUpAxis" number_of_elements="1"
                         default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="X" />
          <Entry value="1" text="Y" />
          <Entry value="2" text="Z" />
        </EnumerationDomain>
        <Documentation>The axis a placement's rotation turns about (Y: Xfrog's).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Strict" command="SetStrict" number_of_elements="1"
                         default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Any failed tree fails the whole read.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SplitTrees" command="SetSplitTrees" number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>A file of several trees (a QSM plot, an OBJ of several trunks) gives
          one block per tree.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="ApplyPlacement" command="SetApplyPlacement"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>Bake each placement into the points, for drawing without the forest
          mapper (leave off to remodel).</Documentation>
      </IntVectorProperty>
      <Hints>
        <ReaderFactory extensions="list forest" file_description="Tree forest list" />
      </Hints>
    </SourceProxy>
    <SourceProxy name="QSMReader" class="vtkQSMReader" label="QSM Reader">
      <Documentation short_help="Reads a QSM cylinder table of a laser-scanned tree."
                     long_help="Reads a quantitative structure model (TreeQSM .mat or text, SimpleForest/rTwig or aRchi CSV) into the skeleton that Tree Skeleton writes, ready for Tree Branch Wrapper or Tree Remodel.">
        The output is the bones as lines with Width, BoneId, BranchId, Level, ParentBoneId and
        the branch table, plus the QSM's own cylinder and branch ids (QSMCylinderId,
        QSMBranchId) and MeasuredWidths, so Tree Remodel keeps the measured diameters.
      </Documentation>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1"
                            animateable="0" panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>The QSM table to read.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="Format" command="SetFormat" number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Automatic" />
          <Entry value="1" text="SimpleForest / rTwig CSV" />
          <Entry value="2" text="aRchi CSV" />
          <Entry value="3" text="TreeQSM text" />
          <Entry value="4" text="TreeQSM .mat" />
        </EnumerationDomain>
        <Documentation>The table's format; Automatic tells them apart by the name (.mat) and
          the header.</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="ColumnNames" command="SetColumnNames" number_of_elements="1"
                            default_values="" panel_visibility="advanced">
        <Documentation>For other tables: role=column pairs, comma separated (e.g.
          id=cyl,parent=par,radius=r,startX=x0,...); a column is a header name or a 1-based
          index.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="Simplify" command="SetSimplify" number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>Merge runs of nearly collinear cylinders into one bone.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SimplifyTolerance" command="SetSimplifyTolerance"
                            number_of_elements="1" default_values="0.5"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="10" />
        <Documentation>How far a merged bone may pass from a dropped joint, as a fraction of
          the radius there.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="SeparateTrees" command="SetSeparateTrees"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>A table with several parentless cylinders holds several trees (a
          plot): each starts a stem, and TreeId says which tree each bone belongs to. Off,
          such a table is an error.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Recenter" command="SetRecenter" number_of_elements="1"
                         default_values="1" panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Never" />
          <Entry value="1" text="Automatic (georeferenced data)" />
          <Entry value="2" text="Always" />
        </EnumerationDomain>
        <Documentation>Move the stem base to the origin (field QSMOrigin keeps the shift).</Documentation>
      </IntVectorProperty>
      <Hints>
        <ReaderFactory extensions="csv txt mat" file_description="QSM cylinder table" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
  <ProxyGroup name="filters">
    <SourceProxy name="SkeletonExtractor" class="vtkSkeletonExtractor" label="Tree Skeleton">
      <Documentation short_help="Extracts the bone hierarchy of an Xfrog tree."
                     long_help="Turns cross-section midpoints into bones, finds each branch's parent on the previous level and simplifies higher levels (Reynolds et al. 2011, section 3.1).">
        One line per bone with Width, BoneId, BranchId, Level, ParentBoneId and
        PositionAlongBranch; the branch hierarchy in field data.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>Branches read by the Xfrog Tree Reader.</Documentation>
      </InputProperty>
      <IntVectorProperty name="Simplify" command="SetSimplify" number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>Redefine higher-level branches by their root and their children's roots.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="OrphanDistanceFactor" command="SetOrphanDistanceFactor"
                            number_of_elements="1" default_values="4.0"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Roots farther than this times the parent width are orphans.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="OrphanPolicy" command="SetOrphanPolicy" number_of_elements="1"
                         default_values="0" panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Attach to nearest lower level" />
          <Entry value="1" text="Drop" />
        </EnumerationDomain>
        <Documentation>What to do with branches far from every parent candidate.</Documentation>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="Tree Remodel" />
      </Hints>
    </SourceProxy>
    <SourceProxy name="BranchWrapper" class="vtkBranchWrapper" label="Tree Branch Wrapper">
      <Documentation short_help="Wraps a tree skeleton in one continuous low-poly mesh."
                     long_help="Builds rings of four vertices around every joint, knuckles with openings where children join, and closes the tips (Reynolds et al. 2011, section 3.2).">
        One manifold triangle mesh (open only at the trunk base) with BranchId, Level and
        FaceArea per face, texture coordinates and construction bone influences per vertex,
        and the bone table in field data.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>A skeleton made by Tree Skeleton.</Documentation>
      </InputProperty>
      <IntVectorProperty name="WidthModel" command="SetWidthModel" number_of_elements="1"
                         default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Expression 1 (paper)" />
          <Entry value="1" text="File widths" />
          <Entry value="2" text="Automatic" />
        </EnumerationDomain>
        <Documentation>Ring widths from the paper's 1/x curve or from the file; Automatic
          keeps measured widths (a QSM) and uses Expression 1 for modelled ones.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="MinimumWidthFraction" command="SetMinimumWidthFraction"
                            number_of_elements="1" default_values="0.05"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>Smallest ring width as a fraction of the branch root width.</Documentation>
      </DoubleVectorProperty>
      <Hints>
        <ShowInMenu category="Tree Remodel" />
      </Hints>
    </SourceProxy>
    <SourceProxy name="SkinWeighter" class="vtkSkinWeighter" label="Tree Skin Weights">
      <Documentation short_help="Bone weights of a wrapped tree, known from construction."
                     long_help="BoneIds and BoneWeights per vertex (four bones, summing to 1), from which the tessellation derives every influencing bone per face (Reynolds et al. 2011, section 3.2).">
        Adds point data BoneIds and BoneWeights; with Store Face Bones, also the per-face bone
        lists (cell data FaceBoneOffset and FaceBoneCount, field data FaceBones and
        FaceBoneWeights), which this plugin's own filters and representation derive.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>A mesh made by Tree Branch Wrapper.</Documentation>
      </InputProperty>
      <IntVectorProperty name="SelectedBone" command="SetSelectedBone" number_of_elements="1"
                         default_values="-1">
        <IntRangeDomain name="range" min="-1" />
        <Documentation>Bone whose weight is output as SelectedBoneWeight, to colour the mesh
          by that bone's influence; -1 for none.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="KeepInfluences" command="SetKeepInfluences" number_of_elements="1"
                         default_values="0" panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>Pass the wrapper's construction influences (InfluenceBones,
          InfluenceWeights) on; the normalised BoneIds and BoneWeights replace them.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="StoreFaceBones" command="SetStoreFaceBones" number_of_elements="1"
                         default_values="0" panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>Also store the per-face bone lists (a third of the mesh's memory), for
          tools outside this plugin that read them from a saved file.</Documentation>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="Tree Remodel" />
      </Hints>
    </SourceProxy>
    <SourceProxy name="TreeRemodeler" class="vtkTreeRemodeler" label="Tree Remodel">
      <Documentation short_help="Remodels an Xfrog tree in one step: skeleton, mesh and skin weights."
                     long_help="Runs Tree Skeleton, Tree Branch Wrapper and Tree Skin Weights in one filter, with their defaults but for the properties below (Reynolds et al. 2011, sections 3.1 and 3.2).">
        Output 0 is Tree Skin Weights' output: the continuous skinned mesh with every array
        of the wrapper and the weights. Output 1 is Tree Skeleton's output: the bones and the
        branch hierarchy. If a stage fails, the error names it and both outputs are empty.
      </Documentation>
      <OutputPort name="Mesh" index="0" />
      <OutputPort name="Skeleton" index="1" />
      <OutputPort name="Leaves" index="2" />
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
          <DataType value="vtkPartitionedDataSetCollection" />
        </DataTypeDomain>
        <Documentation>Branches read by the Xfrog Tree Reader.</Documentation>
      </InputProperty>
      <InputProperty name="Leaves" port_index="1" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
          <DataType value="vtkPartitionedDataSetCollection" />
        </DataTypeDomain>
        <Hints>
          <Optional />
        </Hints>
        <Documentation>Optional: the Xfrog Tree Reader's Leaves output. Output 2 (Leaves)
          then holds them hung on the mesh's bones; group it with the Mesh (Group Datasets)
          to draw both with the Tree Tessellation representation.</Documentation>
      </InputProperty>
      <IntVectorProperty name="Simplify" command="SetSimplify" number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>Redefine higher-level branches by their root and their children's roots.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="OrphanPolicy" command="SetOrphanPolicy" number_of_elements="1"
                         default_values="0" panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Attach to nearest lower level" />
          <Entry value="1" text="Drop" />
        </EnumerationDomain>
        <Documentation>What to do with branches far from every parent candidate.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="WidthModel" command="SetWidthModel" number_of_elements="1"
                         default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Expression 1 (paper)" />
          <Entry value="1" text="File widths" />
          <Entry value="2" text="Automatic" />
        </EnumerationDomain>
        <Documentation>Ring widths from the paper's 1/x curve or from the file; Automatic
          keeps measured widths (a QSM) and uses Expression 1 for modelled ones.</Documentation>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="Tree Remodel" />
      </Hints>
    </SourceProxy>
    <SourceProxy name="TreeWind" class="vtkWindAnimator" label="Tree Wind">
      <Documentation short_help="Poses a skinned tree in the wind at the animation time."
                     long_help="Adds field data BonePose: one rigid rest-to-posed transform per bone (12 floats, the rows of [R | t]), stacked from the trunk to the tips so that joints stay closed. Branches bend downwind by their slenderness and level, sway at their own frequencies, and gusts come and go; the pose is a function of the time and the seed.">
        The input passes through unchanged (shallow copy) with field data BonePose added.
        The filter reports time steps (NumberOfTimeSteps over AnimationTimeRange), so the
        animation toolbar plays it; any time may be requested. Follow it with Tree Skin
        Deformer to see or save the posed mesh.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
          <DataType value="vtkPartitionedDataSetCollection" />
        </DataTypeDomain>
        <Documentation>A mesh made by Tree Skin Weights (it carries the bone table).</Documentation>
      </InputProperty>
      <DoubleVectorProperty name="WindStrength" command="SetWindStrength"
                            number_of_elements="1" default_values="1.0">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>Scales every bend; 0 gives the rest pose exactly.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="WindDirection" command="SetWindDirection"
                            number_of_elements="3" default_values="1 0 0">
        <Documentation>Where the wind blows to, in model coordinates; only its part across
          the trunk counts.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="GustStrength" command="SetGustStrength"
                            number_of_elements="1" default_values="0.6">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>Gusts add up to this times the wind strength.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="GustFrequency" command="SetGustFrequency"
                            number_of_elements="1" default_values="0.15"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>Gusts per second (Hz).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="GustFrontSpeed" command="SetGustFrontSpeed"
                            number_of_elements="1" default_values="4"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.000001" max="1000000" />
        <Documentation>Several trees: the speed (world units per second) at which a gust
          front crosses them downwind, so neighbours sway alike.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SwayFrequency" command="SetSwayFrequency"
                            number_of_elements="1" default_values="0.5"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>Sway of the trunk level in Hz; each level up sways 40% faster.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Flexibility" command="SetFlexibility"
                            number_of_elements="1" default_values="1.0">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>How far a branch of a given slenderness bends (stiff wood &lt; 1 &lt; supple).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Seed" command="SetSeed" number_of_elements="1"
                         default_values="2011" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" />
        <Documentation>Seed of the per-branch phases and frequencies and of the gusts.</Documentation>
      </IntVectorProperty>
      <!-- Not named TimeRange: that name is the information property below, which the
           time keeper reads. -->
      <DoubleVectorProperty name="AnimationTimeRange" command="SetTimeRange"
                            number_of_elements="2" default_values="0 10">
        <Documentation>First and last time reported to the animation, in seconds.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="NumberOfTimeSteps" command="SetNumberOfTimeSteps"
                         number_of_elements="1" default_values="241">
        <IntRangeDomain name="range" min="0" />
        <Documentation>Time steps reported, evenly over AnimationTimeRange (241 over 10 s:
          24 per second); 0 reports only the range (Real Time / Sequence animation).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="TimestepValues" information_only="1" repeatable="1">
        <TimeStepsInformationHelper />
        <Documentation>The time steps the filter reports.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="TimeRange" information_only="1">
        <TimeRangeInformationHelper />
        <Documentation>The time range the filter reports.</Documentation>
      </DoubleVectorProperty>
      <Hints>
        <ShowInMenu category="Tree Remodel" />
      </Hints>
    </SourceProxy>
    <SourceProxy name="TreeRefinement" class="vtkTreeRefinement" label="Tree Refinement">
      <Documentation short_help="The high-detail mesh that the tessellation mapper draws, made on the CPU."
                     long_help="Refines every face of a skinned tree mesh as the GPU's tessellation stages do for a viewer at CameraPosition: Expression 2 picks each face's level, faces of a level beyond its cull distance are dropped, and the new vertices are rounded around the bones (Expression 3) and displaced by the bark map.">
        The output has point Normals and cell SourceFaceId, Level and BranchId; it is as
        closed as the base mesh. With BonePose on the input (Tree Wind), it is posed too.
        Save it as .vtp to use the refined tree elsewhere. Distances are in world units;
        0 for MaxTessellationDistance means 3 times the diagonal of the tree's bounds.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>A mesh made by Tree Skin Weights or Tree Remodel.</Documentation>
      </InputProperty>
      <DoubleVectorProperty name="CameraPosition" command="SetCameraPosition"
                            number_of_elements="3" default_values="0 0 0">
        <Documentation>Where the viewer stands: each face's level depends on its distance
          from here.</Documentation>
      </DoubleVectorProperty>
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
      <DoubleVectorProperty name="TessellationStartDistance" command="SetTessellationStartDistance"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Faces farther than this stay unrefined; 0: MaxTessellationDistance.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="LevelFalloff" command="SetLevelFalloff"
                            number_of_elements="1" default_values="0.5">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>Branch level L weighs LevelFalloff^L: the trunk and limbs refine first.</Documentation>
      </DoubleVectorProperty>
      <!-- A string property only to give the pair its types: (int level, double distance). -->
      <StringVectorProperty name="LevelCullDistances" command="SetLevelCullDistance"
                            clean_command="RemoveAllLevelCullDistances" repeat_command="1"
                            number_of_elements_per_command="2" number_of_elements="0"
                            element_types="0 1">
        <Documentation>Pairs (branch level, distance): faces of that level farther than the
          distance are dropped (paper, Figure 4). Empty: nothing is culled.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="WidthMode" command="SetWidthMode" number_of_elements="1"
                         default_values="1" panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Expression 1" />
          <Entry value="1" text="Base mesh" />
        </EnumerationDomain>
        <Documentation>Widths from Expression 1 at the closest bone point (never thinner than
          the base mesh), or the base mesh's own distances from the bones.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="MinimumWidthFraction" command="SetMinimumWidthFraction"
                            number_of_elements="1" default_values="0.05"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>Smallest Expression 1 width, as a fraction of the root width.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="JunctionFalloff" command="SetJunctionFalloff"
                            number_of_elements="1" default_values="2"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="1" max="1000" />
        <Documentation>How much more a bone one level lower counts at a junction; 1: plain
          interpolation.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ChildWeightExponent" command="SetChildWeightExponent"
                            number_of_elements="1" default_values="3"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="1" max="16" />
        <Documentation>The power a branch's first bone's weight is raised to at its junction, so
          the child's root shapes only the faces close to it and the parent stays round; 1: the
          paper's plain blend.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="DisplacementScale" command="SetDisplacementScale"
                            number_of_elements="1" default_values="0.15">
        <Documentation>Bark relief: a map value h in [0, 1] moves the surface out by
          DisplacementScale x (2h - 1) x the branch's root radius; 0: none.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="DisplacementBandLimit" command="SetDisplacementBandLimit"
                            number_of_elements="1" default_values="1"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="-16" max="16" />
        <Documentation>Octaves below what the tessellation can carry that the bark map is
          band-limited to (its mipmap level per bone), so coarse faces get no aliasing noise;
          -16: the map's full resolution everywhere.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="NumberOfThreads" command="SetNumberOfThreads"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="1024" />
        <Documentation>Threads for the refinement; 0: one per core.</Documentation>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="Tree Remodel" />
      </Hints>
    </SourceProxy>
    <SourceProxy name="TreeSkinDeformer" class="vtkSkinDeformer" label="Tree Skin Deformer">
      <Documentation short_help="Poses a skinned tree mesh on the CPU (linear blend skinning)."
                     long_help="Moves every point by its BoneIds and BoneWeights and the field data BonePose (from Tree Wind, or your own: one 12- or 16-component transform per bone), turns point normals alike and poses the bone table.">
        Connectivity is untouched, so the posed mesh is as closed as the rest mesh; BonePose
        is removed from the output. Without BonePose the input passes through unchanged.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>A mesh made by Tree Skin Weights and posed by Tree Wind.</Documentation>
      </InputProperty>
      <Hints>
        <ShowInMenu category="Tree Remodel" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
  <ProxyGroup name="writers">
    <WriterProxy name="TreeGLTFWriter" class="vtkTreeGLTFWriter" label="Tree glTF 2.0 (skinned)">
      <Documentation short_help="Remodelled tree as glTF 2.0 with its skin and a wind clip.">
        Writes the output of Tree Remodel (or Tree Skin Weights) as glTF 2.0: the skinned
        mesh, one joint per bone and, with AnimationDuration above 0, a wind animation
        sampled from a default Tree Wind. .glb is binary, .gltf JSON with the buffer embedded.
        The leaves (Tree Remodel's third output) are not written from ParaView: Save Data
        writes one output port; tree-remodel export writes them.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
      </InputProperty>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1">
        <FileListDomain name="files" />
      </StringVectorProperty>
      <IntVectorProperty name="MaxJoints" command="SetMaxJoints" number_of_elements="1"
        default_values="0">
        <IntRangeDomain name="range" min="0" max="65536" />
        <Documentation>0: one joint per bone; else merge the smallest branches.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="AnimationDuration" command="SetAnimationDuration"
        number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" max="3600" />
        <Documentation>Seconds of wind clip; 0: no animation.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="FramesPerSecond" command="SetFramesPerSecond"
        number_of_elements="1" default_values="24">
        <DoubleRangeDomain name="range" min="0.01" max="1000" />
      </DoubleVectorProperty>
      <IntVectorProperty name="LoopAnimation" command="SetLoopAnimation" number_of_elements="1"
        default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Make the clip loop without a jump (the last keyframe equals the first).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="BarkColor" command="SetBarkColor" number_of_elements="3"
        default_values="0.30 0.20 0.13">
        <DoubleRangeDomain name="range" min="0 0 0" max="1 1 1" />
        <Documentation>Base colour of the bark material (linear RGB).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="BakeNormalMap" command="SetBakeNormalMap" number_of_elements="1"
        default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Bake a tangent-space bark normal map from the tessellation mapper's
          built-in displacement map into the file (the bark material's normalTexture, on
          TEXCOORD_1).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="DisplacementScale" command="SetDisplacementScale"
        number_of_elements="1" default_values="0.15">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>Strength of the displacement the normal map is baked from, as the
          mapper's DisplacementScale.</Documentation>
      </DoubleVectorProperty>
      <Hints>
        <WriterFactory extensions="glb gltf" file_description="Tree glTF 2.0 (skinned)" />
      </Hints>
    </WriterProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
