<sweep name="interrupt" scene="single_link_pd.xml" seed="11">
  <description>Six long cases (a few tenths of a second each), for interrupting a campaign
    mid-way.</description>
  <set param="duration" value="120"/>
  <grid param="kp" values="200 400 800"/>
  <seeds count="2"/>
</sweep>
