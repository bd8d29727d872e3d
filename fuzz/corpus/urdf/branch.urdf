<robot name="b"><link name="a"/><link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link><link name="c"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/></joint><joint name="j2" type="prismatic"><parent link="a"/><child link="c"/><limit lower="-1" upper="1"/></joint></robot>
