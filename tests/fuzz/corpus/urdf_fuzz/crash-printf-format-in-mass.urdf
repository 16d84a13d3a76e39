<robot name="p"><link name="a"><inertial><mass value="1%s%s%s%s%n"/></inertial></link></robot>
