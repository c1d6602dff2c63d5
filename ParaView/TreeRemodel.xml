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
                            default_values="leaf,needle,flower,blossom,frond">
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
  </ProxyGroup>
</ServerManagerConfiguration>
