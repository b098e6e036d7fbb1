<?xml version="1.0"?>
<LandXML xmlns="http://www.landxml.org/schema/LandXML-1.2" version="1.2">
<Units><Metric angularUnit="grads" linearUnit="meter"/></Units>
<Survey>
  <InstrumentSetup id="s1" stationName="STN1" instrumentHeight="0"><InstrumentPoint/></InstrumentSetup>
  <ObservationGroup id="g1" setupID="s1">
    <RawObservation setupID="s1" horizAngle="123.4567" zenithAngle="98.7654"
        slopeDistance="5.4321" targetHeight="0" directFace="true"><TargetPoint name="M01"/></RawObservation>
    <RawObservation setupID="s1" horizAngle="323.4569" zenithAngle="301.2348"
        slopeDistance="5.4322" targetHeight="0" directFace="false"><TargetPoint name="M01"/></RawObservation>
  </ObservationGroup>
</Survey>
</LandXML>
