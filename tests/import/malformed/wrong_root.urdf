<?xml version="1.0"?>
<robots name="bad"> <!--here-->
</robots>
