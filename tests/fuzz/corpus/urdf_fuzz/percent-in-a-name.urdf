<robot name="p"><link name="a%s%n"/></robot>
