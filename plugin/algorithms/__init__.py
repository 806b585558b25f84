"""Processing algorithms of the ``optimaltin`` provider, one module each."""
from .delaunay_tin import DelaunayTinAlgorithm
from .min_stabbing import MinStabbingAlgorithm
from .mwt import MwtAlgorithm
from .orderk_tin import OrderKTinAlgorithm
from .polygon_tin import PolygonTinAlgorithm
from .tin_statistics import TinStatisticsAlgorithm

#: The provider's algorithms, in toolbox order.
ALGORITHMS = (DelaunayTinAlgorithm, OrderKTinAlgorithm, PolygonTinAlgorithm, MwtAlgorithm, MinStabbingAlgorithm,
              TinStatisticsAlgorithm)
