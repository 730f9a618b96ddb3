<sweep scene="a.xml"><seeds values="3 17 42"/><metrics names="*"/></sweep>
