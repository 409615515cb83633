<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="TetFlipOptimizer" class="vtkTetFlipOptimizer"
                 label="VoxelTet Tet Flip Optimizer">
      <Documentation short_help="Improve a tet mesh by flips, boundary enhancement and smoothing."
                     long_help="A priority queue on the worst tet applies the flip (2-3, 3-2, 4-4, edge removal, multi-face, 5-4, coplanar boundary 2-2 / interface 4-4) that most raises the local worst quality, with vertex smoothing when no flip helps (Dardenne, Valette et al. 2009, 4.2.2-4.2.3).">
        Output: the optimised tets with MaterialId and VertexClass, the input point arrays, and
        in the field data the flip counts and the quality statistics before and after.
      </Documentation>
      <InputProperty name="Input" port_index="0" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkUnstructuredGrid"/>
        </DataTypeDomain>
        <Documentation>A tetrahedral mesh with an integer MaterialId cell array.</Documentation>
      </InputProperty>
      <InputProperty name="Image" port_index="1" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="any" number_of_components="1"/>
        <Documentation>Optional: the labeled image (or, with UseIsoValue, the grey-value image) for the boundary enhancement and the surface fit.</Documentation>
        <Hints>
          <Optional/>
        </Hints>
      </InputProperty>
      <StringVectorProperty name="LabelArrayName" command="SetLabelArrayName"
                            number_of_elements="1" default_values="" label="Labels">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Image" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>The image's integer label array (point or cell data); empty: its scalars.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="QualityMeasure" command="SetQualityMeasure"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Minimal dihedral angle"/>
          <Entry value="1" text="Radius ratio"/>
          <Entry value="2" text="Mean ratio"/>
        </EnumerationDomain>
        <Documentation>The quality the priority queue improves (default: minimal dihedral angle).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="TargetQuality" command="SetTargetQuality"
                            number_of_elements="1" default_values="40">
        <DoubleRangeDomain name="range" min="0" max="180"/>
        <Documentation>Tets below this quality are worked on (degrees, or a ratio in (0,1]).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Smoothing" command="SetSmoothing" number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Interleave optimisation-based vertex smoothing with the flips.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SmoothBoundaryVertices" command="SetSmoothBoundaryVertices"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>With smoothing, let vertices of a curved boundary or interface (not curves
          or corners) slide on the input's surface: tangential step, projected back onto the
          input's surface triangles, then corrected along the volume gradient so that the
          volumes around the vertex are kept.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Smoothing" value="1"/>
        </Hints>
      </IntVectorProperty>
      <IntVectorProperty name="SmoothCurveVertices" command="SetSmoothCurveVertices"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>With smoothing, let vertices of a junction curve (three labels, or the
          boundary and an interface) slide along the input's curve: a step along the curve,
          projected back onto its segments. Corners stay.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Smoothing" value="1"/>
        </Hints>
      </IntVectorProperty>
      <DoubleVectorProperty name="MaximumNormalDeviation" command="SetMaximumNormalDeviation"
                            number_of_elements="1" default_values="30"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="180"/>
        <Documentation>Largest angle (degrees) between a surface face around a sliding curve vertex
          and its interface's normal there; a face beyond it may not turn further. 180: no bound.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Smoothing" value="1"/>
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="BoundaryEnhancement" command="SetBoundaryEnhancement"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>With an image: flip or relabel tets that cover voxels of other labels.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="FitSurface" command="SetFitSurface"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>With an image: move boundary and interface vertices onto the smooth
          sub-voxel surface of the labels (of a grey image with UseIsoValue: its iso-surface;
          every move guarded). Off keeps the voxel-face surface.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="BalanceVolumes" command="SetBalanceVolumes"
                         number_of_elements="1" default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>With FitSurface on a label image: after the last fit, move the boundary
          and interface vertices (at most one voxel, every move guarded) so that every label
          has the volume of its voxels.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="FitSurface" value="1"/>
        </Hints>
      </IntVectorProperty>
      <DoubleVectorProperty name="SurfaceSmoothingScale" command="SetSurfaceSmoothingScale"
                            number_of_elements="1" default_values="1" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.25" max="3"/>
        <Documentation>Standard deviation, in voxels, of the Gaussian that smooths the labels
          into the target surface of FitSurface.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="FitSurface" value="1"/>
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="UseIsoValue" command="SetUseIsoValue" number_of_elements="1"
                         default_values="0" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>For a grey-value image (e.g. the clustering's output of one): the domain is
          where the value is at least IsoValue, and FitSurface moves the boundary vertices onto
          the trilinear iso-surface of the grey values. Set it as for the clustering.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="IsoValue" command="SetIsoValue" number_of_elements="1"
                            default_values="0.5" panel_visibility="advanced">
        <Documentation>Threshold used with UseIsoValue (the clustering's).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="UseIsoValue" value="1"/>
        </Hints>
      </DoubleVectorProperty>
      <IdTypeVectorProperty name="BackgroundLabel" command="SetBackgroundLabel"
                            number_of_elements="1" default_values="0">
        <Documentation>Label of the image voxels outside the domain (any 64-bit integer).</Documentation>
      </IdTypeVectorProperty>
      <IntVectorProperty name="NumberOfSmoothingPasses" command="SetNumberOfSmoothingPasses"
                         number_of_elements="1" default_values="4" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="50"/>
        <Documentation>Rounds of flip queue and smoothing sweep after the first queue.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Smoothing" value="1"/>
        </Hints>
      </IntVectorProperty>
      <IntVectorProperty name="MaximumNumberOfIterations" command="SetMaximumNumberOfIterations"
                         number_of_elements="1" default_values="600000" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="1000000000"/>
        <Documentation>Budget of queue pops per flip pass.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="WorkPerTet" command="SetWorkPerTet" number_of_elements="1"
                            default_values="100" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="1" max="1000000"/>
        <Documentation>Budget of queue pops over the whole run, per input tet (plus 1000): the
        optimizer ends in a time proportional to the mesh size; reaching it ends the
        optimisation with a warning (the mesh stays valid).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="InteriorFlips" command="SetInteriorFlips" number_of_elements="1"
                         default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Use 2-3, 3-2, 4-4, edge removal, multi-face and 5-4 flips.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="BoundaryFlips" command="SetBoundaryFlips" number_of_elements="1"
                         default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Use 2-2 / 4-4 flips on coplanar boundary and interface faces.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="CoplanarityTolerance" command="SetCoplanarityTolerance"
                            number_of_elements="1" default_values="5" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="10"/>
        <Documentation>Degrees up to which interface faces count as coplanar for an interface flip; each material's volume then changes by at most 0.5 % over the run. Domain-boundary flips stay exact (0: exactly coplanar everywhere, volumes exactly kept).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="BoundaryFlips" value="1"/>
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="RemoveBoundarySlivers" command="SetRemoveBoundarySlivers"
                         number_of_elements="1" default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Remove a flat tet on the curved boundary, or a thin lens of them, when
          nothing else raises it (a surface change: with BoundaryFlips only).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="BoundaryFlips" value="1"/>
        </Hints>
      </IntVectorProperty>
      <DoubleVectorProperty name="BoundarySliverAngle" command="SetBoundarySliverAngle"
                            number_of_elements="1" default_values="20" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="45"/>
        <Documentation>Largest surface turn (degrees) such a removal may cause.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="RemoveBoundarySlivers" value="1"/>
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="RelabelInterfaceSlivers" command="SetRelabelInterfaceSlivers"
                         number_of_elements="1" default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Give a flat tet between materials, which nothing else raises, to the
          neighbouring material sharing the most face area with it (within each material's
          0.5 % volume budget, never removing a component, keeping the materials
          manifold). With BoundaryFlips only; none with CoplanarityTolerance 0. With the
          image, FitSurface and Smoothing it also lets a tet below half the TargetQuality move
          one of its junction-curve or corner vertices freely, within a volume and area
          budget (the relocation), or else contract one of its edges and put the removed
          vertex back on a long interface edge (the contraction: N stays exact).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="MaximumRingSize" command="SetMaximumRingSize"
                         number_of_elements="1" default_values="7" panel_visibility="advanced">
        <IntRangeDomain name="range" min="3" max="10"/>
        <Documentation>Largest number of tets around an edge for edge removal.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="InteriorFlips" value="1"/>
        </Hints>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfThreads" command="SetNumberOfThreads"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="1024"/>
        <Documentation>Threads (0: all cores); the result does not depend on it.</Documentation>
      </IntVectorProperty>
      <PropertyGroup label="Flips">
        <Property name="QualityMeasure"/>
        <Property name="TargetQuality"/>
        <Property name="InteriorFlips"/>
        <Property name="MaximumRingSize"/>
        <Property name="MaximumNumberOfIterations"/>
        <Property name="WorkPerTet"/>
      </PropertyGroup>
      <PropertyGroup label="Boundary">
        <Property name="BoundaryFlips"/>
        <Property name="CoplanarityTolerance"/>
        <Property name="RemoveBoundarySlivers"/>
        <Property name="BoundarySliverAngle"/>
        <Property name="RelabelInterfaceSlivers"/>
      </PropertyGroup>
      <PropertyGroup label="Smoothing">
        <Property name="Smoothing"/>
        <Property name="SmoothBoundaryVertices"/>
        <Property name="SmoothCurveVertices"/>
        <Property name="MaximumNormalDeviation"/>
        <Property name="NumberOfSmoothingPasses"/>
      </PropertyGroup>
      <PropertyGroup label="Image">
        <Property name="LabelArrayName"/>
        <Property name="BackgroundLabel"/>
        <Property name="BoundaryEnhancement"/>
        <Property name="FitSurface"/>
        <Property name="BalanceVolumes"/>
        <Property name="SurfaceSmoothingScale"/>
        <Property name="UseIsoValue"/>
        <Property name="IsoValue"/>
      </PropertyGroup>
      <PropertyGroup label="Execution">
        <Property name="NumberOfThreads"/>
      </PropertyGroup>
      <Hints>
        <ShowInMenu category="VoxelTet"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
